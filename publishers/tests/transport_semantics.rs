//! What a node may rely on from either transport: validation at the subscriber, safe overflow with
//! counted drops, latched history, explicit limits, and isolation between runs.

mod common;

use publishers::msg::imu::Imu;
use publishers::msg::scan::Scan;
use publishers::topic;
use publishers::transport::ipc::IpcTransport;
use publishers::transport::local::LocalTransport;
use publishers::transport::{Publisher, RunId, Subscriber, Transport, TransportError};
use publishers::{Message, RejectKind};

fn ipc(label: &str) -> IpcTransport {
    IpcTransport::new(&RunId::unique(label).unwrap(), "test-node").unwrap()
}

fn local() -> LocalTransport {
    LocalTransport::new(&RunId::new("local").unwrap())
}

fn rejects_bad_messages_and_passes_the_next_good_one<Tr: Transport>(tr: &Tr) {
    let mut tx = tr.publisher(topic::IMU_BASE).unwrap();
    let mut rx = tr.subscriber(topic::IMU_BASE).unwrap();
    let mut nan = common::imu(0);
    nan.gyro[1] = f64::NAN;
    let mut huge = common::imu(1);
    huge.accel[0] = 1.0e6;
    let good = common::imu(2);
    let mut old = common::imu(3);
    old.header.stamp_ns = good.header.stamp_ns - 1;
    for m in [&nan, &huge, &good, &old] {
        tx.send(m).unwrap();
    }
    let got = rx.try_recv().unwrap().expect("the good message passes");
    assert_eq!(got.as_bytes(), good.as_bytes());
    assert_eq!(
        rx.try_recv().unwrap(),
        None,
        "a stamp going backwards is rejected"
    );
    let s = rx.stats();
    assert_eq!(s.received, 4);
    assert_eq!(s.accepted, 1);
    assert_eq!(s.rejected(RejectKind::NonFinite), 1);
    assert_eq!(s.rejected(RejectKind::OutOfRange), 1);
    assert_eq!(s.rejected(RejectKind::StampBackwards), 1);
    assert_eq!(s.dropped, 0);

    // A large message read in place: an over-capacity count is caught before anyone indexes with it.
    let mut stx = tr.publisher(topic::SCAN).unwrap();
    let mut srx = tr.subscriber(topic::SCAN).unwrap();
    stx.send_with(|m: &mut Scan| {
        *m = common::scan(0);
        m.count = 361;
    })
    .unwrap();
    stx.send_with(|m: &mut Scan| *m = common::scan(1)).unwrap();
    let seq = srx.recv_with(|m| m.header.seq).unwrap();
    assert_eq!(seq, Some(1));
    assert_eq!(srx.stats().rejected(RejectKind::OverCapacity), 1);
}

fn full_queue_drops_oldest_and_counts_it<Tr: Transport>(tr: &Tr) {
    let mut tx = tr.publisher(topic::IMU_BASE).unwrap();
    let mut rx = tr.subscriber(topic::IMU_BASE).unwrap();
    let buffer = topic::IMU_BASE.sizing.subscriber_buffer as u64;
    // Losses are counted from sequence gaps, so the subscriber must have seen where the stream was.
    tx.send(&common::imu(0)).unwrap();
    assert!(rx.try_recv().unwrap().is_some());
    let sent = 1 + buffer + 3;
    for k in 1..sent {
        tx.send(&common::imu(k)).unwrap();
    }
    let mut seqs = Vec::new();
    let n = rx
        .drain(usize::MAX, |m: &Imu| seqs.push(m.header.seq))
        .unwrap();
    assert_eq!(n as u64, buffer);
    assert_eq!(
        seqs,
        (4..sent).collect::<Vec<_>>(),
        "the newest are kept, in order"
    );
    assert_eq!(rx.stats().dropped, 3);
}

fn drain_is_bounded<Tr: Transport>(tr: &Tr) {
    let mut tx = tr.publisher(topic::IMU_CAMERA).unwrap();
    let mut rx = tr.subscriber(topic::IMU_CAMERA).unwrap();
    for k in 0..5 {
        tx.send(&common::imu(k)).unwrap();
    }
    assert_eq!(rx.drain(2, |_| {}).unwrap(), 2);
    assert_eq!(rx.latest().unwrap().map(|m| m.header.seq), Some(4));
}

fn late_subscriber_gets_the_latched_plan<Tr: Transport>(tr: &Tr) {
    let mut tx = tr.publisher(topic::PLAN).unwrap();
    tx.send(&common::plan(0)).unwrap();
    tx.send(&common::plan(1)).unwrap();
    let mut rx = tr.subscriber(topic::PLAN).unwrap();
    tx.update_connections().unwrap();
    let got = rx
        .try_recv()
        .unwrap()
        .expect("history delivers the last plan");
    assert_eq!(got.as_bytes(), common::plan(1).as_bytes());
    assert_eq!(rx.try_recv().unwrap(), None);
}

fn limits_are_typed_errors_naming_service_and_limit<Tr: Transport>(tr: &Tr) {
    let max = topic::CMD_MOTORS.sizing.max_subscribers;
    let _held: Vec<_> = (0..max)
        .map(|_| tr.subscriber(topic::CMD_MOTORS).unwrap())
        .collect();
    match tr.subscriber(topic::CMD_MOTORS) {
        Err(e @ TransportError::Limit { .. }) => {
            let text = e.to_string();
            assert!(text.contains("/cmd/motors"), "{text}");
            assert!(text.contains("max_subscribers"), "{text}");
        }
        Err(other) => panic!("expected a limit error, got {other}"),
        Ok(_) => panic!("expected a limit error, got a subscriber"),
    }
    let maxp = topic::CMD_MOTORS.sizing.max_publishers;
    let _pubs: Vec<_> = (0..maxp)
        .map(|_| tr.publisher(topic::CMD_MOTORS).unwrap())
        .collect();
    assert!(matches!(
        tr.publisher(topic::CMD_MOTORS),
        Err(TransportError::Limit {
            limit: "max_publishers",
            ..
        })
    ));
}

fn restarted_publisher_starts_a_new_stream<Tr: Transport>(tr: &Tr) {
    let mut rx = tr.subscriber(topic::ENCODERS_WHEELS).unwrap();
    let mut tx = tr.publisher(topic::ENCODERS_WHEELS).unwrap();
    for k in 5..7 {
        tx.send(&common::wheel_encoders(k)).unwrap();
    }
    let mut seqs = Vec::new();
    rx.drain(usize::MAX, |m| seqs.push(m.header.seq)).unwrap();
    // iceoryx2 takes a dead publisher's unread samples with it, so read before it goes.
    drop(tx);
    // The restarted publisher counts from 0 again and its simulated clock restarts too.
    let mut tx = tr.publisher(topic::ENCODERS_WHEELS).unwrap();
    tx.send(&common::wheel_encoders(0)).unwrap();
    tx.send(&common::wheel_encoders(1)).unwrap();
    rx.drain(usize::MAX, |m| seqs.push(m.header.seq)).unwrap();
    assert_eq!(seqs, vec![5, 6, 0, 1]);
    assert_eq!(rx.stats().publisher_restarts, 1);
    assert_eq!(rx.stats().dropped, 0);
    assert_eq!(rx.stats().rejected_total(), 0);
}

fn one_wild_stamp_or_seq_does_not_lock_the_stream_out<Tr: Transport>(tr: &Tr) {
    let mut tx = tr.publisher(topic::ENCODERS_CAMERA).unwrap();
    let mut rx = tr.subscriber(topic::ENCODERS_CAMERA).unwrap();
    tx.send(&common::camera_encoder(0)).unwrap();
    let mut future = common::camera_encoder(1);
    future.header.stamp_ns = u64::MAX;
    tx.send(&future).unwrap();
    tx.send(&common::camera_encoder(2)).unwrap();
    let mut seqs = Vec::new();
    rx.drain(usize::MAX, |m| seqs.push(m.header.seq)).unwrap();
    assert_eq!(seqs, vec![0, 2]);
    assert_eq!(rx.stats().rejected(RejectKind::StampJump), 1);

    // Invalid content with a garbage seq is rejected without faking drops or a restart.
    let mut imu_tx = tr.publisher(topic::IMU_BASE).unwrap();
    let mut imu_rx = tr.subscriber(topic::IMU_BASE).unwrap();
    imu_tx.send(&common::imu(0)).unwrap();
    let mut bad = common::imu(1);
    bad.header.seq = 1 << 40;
    bad.gyro[0] = f64::NAN;
    imu_tx.send(&bad).unwrap();
    imu_tx.send(&common::imu(1)).unwrap();
    assert_eq!(imu_rx.drain(usize::MAX, |_| {}).unwrap(), 2);
    let s = imu_rx.stats();
    assert_eq!((s.dropped, s.publisher_restarts), (0, 0));
}

fn send_with_starts_from_a_zeroed_sample<Tr: Transport>(tr: &Tr) {
    let mut tx = tr.publisher(topic::CAMERA).unwrap();
    let mut rx = tr.subscriber(topic::CAMERA).unwrap();
    // Dirty every slot the transport may reuse, then fill only the header and a few entries.
    for k in 0..4 {
        if k % 2 == 0 {
            tx.send(&common::camera(k)).unwrap();
        } else {
            tx.send_with(|m| *m = common::camera(k)).unwrap();
        }
    }
    while rx.try_recv().unwrap().is_some() {}
    for k in 4..8 {
        tx.send_with(|m| {
            m.header = common::header(k);
            m.fov = 1.0;
            m.depth_min = 0.4;
            m.depth_max = 4.0;
            m.feature_count = 1;
            m.feature_depth[0] = 1.0;
        })
        .unwrap();
        let got = rx.try_recv().unwrap().expect("a valid frame");
        assert!(got.feature_word.iter().all(|&w| w == 0));
        assert!(got.feature_depth[1..].iter().all(|&d| d.to_bits() == 0));
        assert!(got.ray_depth.iter().all(|&d| d.to_bits() == 0));
    }
}

macro_rules! both {
    ($name:ident) => {
        mod $name {
            #[test]
            fn ipc() {
                super::$name(&super::ipc(stringify!($name)));
            }
            #[test]
            fn local() {
                super::$name(&super::local());
            }
        }
    };
}

both!(rejects_bad_messages_and_passes_the_next_good_one);
both!(full_queue_drops_oldest_and_counts_it);
both!(drain_is_bounded);
both!(late_subscriber_gets_the_latched_plan);
both!(limits_are_typed_errors_naming_service_and_limit);
both!(restarted_publisher_starts_a_new_stream);
both!(one_wild_stamp_or_seq_does_not_lock_the_stream_out);
both!(send_with_starts_from_a_zeroed_sample);

#[test]
fn two_runs_on_one_topic_never_see_each_other() {
    let a = ipc("iso-a");
    let b = ipc("iso-b");
    let mut tx_a = a.publisher(topic::STATE).unwrap();
    let mut tx_b = b.publisher(topic::STATE).unwrap();
    let mut rx_a = a.subscriber(topic::STATE).unwrap();
    let mut rx_b = b.subscriber(topic::STATE).unwrap();
    let mut from_b = common::state(0);
    from_b.slam_source = 1;
    tx_a.send(&common::state(0)).unwrap();
    tx_b.send(&from_b).unwrap();
    tx_a.send(&common::state(1)).unwrap();
    let seen_a: Vec<_> = std::iter::from_fn(|| rx_a.try_recv().unwrap()).collect();
    let seen_b: Vec<_> = std::iter::from_fn(|| rx_b.try_recv().unwrap()).collect();
    assert_eq!(seen_a.len(), 2);
    assert_eq!(seen_a[1].as_bytes(), common::state(1).as_bytes());
    assert_eq!(seen_b.len(), 1);
    assert_eq!(seen_b[0].as_bytes(), from_b.as_bytes());
}
