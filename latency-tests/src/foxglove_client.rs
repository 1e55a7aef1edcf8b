//! A Foxglove WebSocket client for the `live` benchmark: connects as the Foxglove app does
//! (subprotocol `foxglove.sdk.v1`), subscribes to every channel the server advertises, and counts
//! what arrives until the server goes away. It stands in for a user watching the run.

use std::collections::BTreeMap;
use std::net::TcpStream;
use std::time::Duration;

use serde::Serialize;
use serde_json::{Value, json};
use tungstenite::client::IntoClientRequest;
use tungstenite::http::HeaderValue;
use tungstenite::stream::MaybeTlsStream;
use tungstenite::{Message, WebSocket};

/// What the client received.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ClientCounts {
    /// Message-data frames per channel topic.
    pub messages: BTreeMap<String, u64>,
    /// Payload bytes of all of them.
    pub bytes: u64,
}

/// Watches the server at `addr` (`host:port`) until it closes; what arrived.
pub fn watch(addr: &str) -> Result<ClientCounts, String> {
    let mut request = format!("ws://{addr}")
        .into_client_request()
        .map_err(|e| format!("ws://{addr}: {e}"))?;
    request.headers_mut().insert(
        "Sec-WebSocket-Protocol",
        HeaderValue::from_static("foxglove.sdk.v1"),
    );
    let (mut socket, _) = tungstenite::connect(request).map_err(|e| format!("ws://{addr}: {e}"))?;
    if let MaybeTlsStream::Plain(s) = socket.get_mut() {
        // Wakes the loop now and then even if nothing comes; the server's close ends it.
        let _ = s.set_read_timeout(Some(Duration::from_millis(500)));
    }
    Ok(receive(&mut socket))
}

fn receive(socket: &mut WebSocket<MaybeTlsStream<TcpStream>>) -> ClientCounts {
    let mut counts = ClientCounts::default();
    let mut topics: BTreeMap<u32, String> = BTreeMap::new();
    let mut subscribed: std::collections::BTreeSet<u64> = Default::default();
    loop {
        let message = match socket.read() {
            Ok(m) => m,
            Err(tungstenite::Error::Io(e))
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                continue;
            }
            // Closed, reset or anything else: the run is over.
            Err(_) => return counts,
        };
        match message {
            Message::Text(text) => {
                let Ok(v) = serde_json::from_str::<Value>(&text) else {
                    continue;
                };
                if v["op"] != "advertise" {
                    continue;
                }
                let mut subscribe = Vec::new();
                for c in v["channels"].as_array().into_iter().flatten() {
                    let (Some(id), Some(topic)) = (c["id"].as_u64(), c["topic"].as_str()) else {
                        continue;
                    };
                    // A channel made while the client connected can be advertised twice; a
                    // second subscription to it would be refused.
                    if !subscribed.insert(id) {
                        continue;
                    }
                    let sub = topics.len() as u32 + 1;
                    topics.insert(sub, topic.to_owned());
                    subscribe.push(json!({"id": sub, "channelId": id}));
                }
                let op = json!({"op": "subscribe", "subscriptions": subscribe});
                if socket.send(Message::text(op.to_string())).is_err() {
                    return counts;
                }
            }
            // Opcode 1 (message data): subscription id u32, log time u64, payload.
            Message::Binary(bytes) if bytes.len() >= 13 && bytes[0] == 1 => {
                let sub = u32::from_le_bytes([bytes[1], bytes[2], bytes[3], bytes[4]]);
                if let Some(topic) = topics.get(&sub) {
                    *counts.messages.entry(topic.clone()).or_default() += 1;
                    counts.bytes += (bytes.len() - 13) as u64;
                }
            }
            _ => {}
        }
    }
}
