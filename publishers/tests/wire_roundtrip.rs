//! Every message type crosses the wire bit for bit: between two processes over iceoryx2 (through the
//! real `wire-probe echo` child) and through the in-process transport.

mod common;

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use publishers::Message;
use publishers::topic::{self, Topic};
use publishers::transport::ipc::IpcTransport;
use publishers::transport::local::LocalTransport;
use publishers::transport::{Publisher, RunId, Subscriber, Transport};

/// Messages per topic: no more than the smallest subscriber buffer (plan: 2), so none is overwritten.
const PER_TOPIC: u64 = 2;

/// One topic's leg of the round trip: what was sent, and what came back.
trait Leg {
    fn send(&mut self);
    fn poll(&mut self) -> usize;
    fn check(&self) -> Result<(), String>;
}

struct TypedLeg<Tr: Transport, T: Message> {
    name: &'static str,
    tx: Tr::Publisher<T>,
    rx: Tr::Subscriber<T>,
    make: fn(u64) -> T,
    got: Vec<T>,
}

impl<Tr: Transport, T: Message> Leg for TypedLeg<Tr, T> {
    fn send(&mut self) {
        for k in 0..PER_TOPIC {
            let msg = (self.make)(k);
            assert_eq!(
                msg.validate(),
                Ok(()),
                "{}: sample {k} must be valid",
                self.name
            );
            if k % 2 == 0 {
                self.tx.send(&msg).unwrap();
            } else {
                self.tx.send_with(|m| *m = msg).unwrap();
            }
        }
    }

    fn poll(&mut self) -> usize {
        let before = self.got.len();
        while let Some(m) = self.rx.try_recv().unwrap() {
            self.got.push(m);
        }
        self.got.len() - before
    }

    fn check(&self) -> Result<(), String> {
        if self.got.len() as u64 != PER_TOPIC {
            return Err(format!(
                "{}: got {} of {PER_TOPIC}",
                self.name,
                self.got.len()
            ));
        }
        for (k, m) in self.got.iter().enumerate() {
            let want = (self.make)(k as u64);
            if m.as_bytes() != want.as_bytes() {
                return Err(format!("{}: message {k} differs in its bytes", self.name));
            }
        }
        if self.rx.stats().rejected_total() != 0 || self.rx.stats().dropped != 0 {
            return Err(format!(
                "{}: unexpected stats {:?}",
                self.name,
                self.rx.stats()
            ));
        }
        Ok(())
    }
}

fn leg<Tr: Transport + 'static, T: Message>(
    send_on: &Tr,
    recv_on: &Tr,
    topic: Topic<T>,
    make: fn(u64) -> T,
) -> Box<dyn Leg>
where
    Tr::Publisher<T>: 'static,
    Tr::Subscriber<T>: 'static,
{
    Box::new(TypedLeg::<Tr, T> {
        name: topic.name,
        rx: recv_on.subscriber(topic).unwrap(),
        tx: send_on.publisher(topic).unwrap(),
        make,
        got: Vec::new(),
    })
}

fn all_legs<Tr: Transport + 'static>(send_on: &Tr, recv_on: &Tr) -> Vec<Box<dyn Leg>> {
    use common::*;
    vec![
        leg(send_on, recv_on, topic::IMU_BASE, imu),
        leg(send_on, recv_on, topic::IMU_CAMERA, imu),
        leg(send_on, recv_on, topic::ENCODERS_WHEELS, wheel_encoders),
        leg(send_on, recv_on, topic::ENCODERS_CAMERA, camera_encoder),
        leg(send_on, recv_on, topic::SCAN, scan),
        leg(send_on, recv_on, topic::CAMERA, camera),
        leg(send_on, recv_on, topic::GROUND_TRUTH, ground_truth),
        leg(send_on, recv_on, topic::CMD_MOTORS, motor_command),
        leg(send_on, recv_on, topic::STATE, state),
        leg(send_on, recv_on, topic::CONTROL_STATUS, control_status),
        leg(send_on, recv_on, topic::ODOM_ICP, icp_odometry),
        leg(send_on, recv_on, topic::LOC_FIX, loc_fix),
        leg(send_on, recv_on, topic::PLAN, plan),
        leg(send_on, recv_on, topic::HEADINGS, headings),
        leg(send_on, recv_on, topic::OBSTACLES, obstacles),
        leg(send_on, recv_on, topic::DIAGNOSTICS, diagnostics),
    ]
}

#[test]
fn every_message_type_round_trips_between_two_processes() {
    let out = RunId::unique("rt-out").unwrap();
    let back = RunId::unique("rt-back").unwrap();
    let send_on = IpcTransport::new(&out, "test-sender").unwrap();
    let recv_on = IpcTransport::new(&back, "test-receiver").unwrap();
    // Publishers on `out`, subscribers on `back`; the child relays out → back.
    let mut legs = all_legs(&send_on, &recv_on);
    let expected = legs.len() as u64 * PER_TOPIC;

    let mut child = Command::new(env!("CARGO_BIN_EXE_wire-probe"))
        .args(["echo", "--from", out.as_str(), "--to", back.as_str()])
        .args([
            "--count",
            &expected.to_string(),
            "--timeout-s",
            "60",
            "--hold",
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn wire-probe");
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    assert_eq!(lines.next().unwrap().unwrap(), "ready");

    for l in &mut legs {
        l.send();
    }
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut received = 0;
    while received < expected && Instant::now() < deadline {
        let n: usize = legs.iter_mut().map(|l| l.poll()).sum();
        received += n as u64;
        if n == 0 {
            std::thread::sleep(Duration::from_millis(1));
        }
    }
    // Only now may the child drop its publishers (and with them any sample we had not read).
    drop(child.stdin.take());
    let status = child.wait().unwrap();
    assert!(status.success(), "echo child failed: {status}");
    assert_eq!(
        lines.next().unwrap().unwrap(),
        format!("forwarded {expected}")
    );
    let failures: Vec<String> = legs.iter().filter_map(|l| l.check().err()).collect();
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn every_message_type_round_trips_in_process() {
    let transport = LocalTransport::new(&RunId::new("local").unwrap());
    let mut legs = all_legs(&transport, &transport);
    for l in &mut legs {
        l.send();
    }
    for l in &mut legs {
        l.poll();
    }
    let failures: Vec<String> = legs.iter().filter_map(|l| l.check().err()).collect();
    assert!(failures.is_empty(), "{failures:#?}");
}
