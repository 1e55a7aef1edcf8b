//! A Foxglove WebSocket client: connects as the Foxglove app does (subprotocol
//! `foxglove.sdk.v1`), subscribes to every channel the server advertises, and hands over what
//! arrives. The `live` benchmark watches a run with it ([`watch`]); the live view's tests read
//! and decode messages with it ([`Client`]).

use std::collections::{BTreeMap, BTreeSet};
use std::net::TcpStream;
use std::time::Duration;

use base64::Engine as _;
use base64::engine::general_purpose::STANDARD as BASE64;
use serde::Serialize;
use serde_json::{Value, json};
use tungstenite::client::IntoClientRequest;
use tungstenite::http::HeaderValue;
use tungstenite::stream::MaybeTlsStream;
use tungstenite::{Message, WebSocket};

/// How long one [`Client::read`] waits for the server before it returns [`Event::Idle`].
const READ_TIMEOUT: Duration = Duration::from_millis(200);

/// A channel as the server advertised it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Channel {
    pub id: u64,
    pub topic: String,
    /// Message encoding (`protobuf` for every channel of swivel's view).
    pub encoding: String,
    pub schema_name: String,
    pub schema_encoding: String,
    /// The schema's bytes (base64-decoded for binary schema encodings such as protobuf).
    pub schema: Vec<u8>,
}

/// What one read of the connection gave.
#[derive(Debug)]
pub enum Event<'a> {
    /// This many channels newly advertised; the client has subscribed to them
    /// ([`Client::channels`]).
    Advertised(usize),
    /// A message on a subscribed channel, logged at `log_time`.
    Message {
        channel: &'a Channel,
        log_time: u64,
        payload: &'a [u8],
    },
    /// Nothing this time (a timeout, or a message of another kind).
    Idle,
}

/// A connection to one server.
pub struct Client {
    socket: WebSocket<MaybeTlsStream<TcpStream>>,
    /// Channels by subscription id (1, 2, … in the order they were advertised).
    subscriptions: BTreeMap<u32, Channel>,
    /// Channel ids subscribed to. A channel made while the client connects can be advertised
    /// twice, and the server refuses a second subscription to it.
    subscribed: BTreeSet<u64>,
    last: Option<Message>,
}

impl Client {
    /// Connects to `addr` (`host:port`).
    pub fn connect(addr: &str) -> Result<Self, String> {
        let mut request = format!("ws://{addr}")
            .into_client_request()
            .map_err(|e| format!("ws://{addr}: {e}"))?;
        request.headers_mut().insert(
            "Sec-WebSocket-Protocol",
            HeaderValue::from_static("foxglove.sdk.v1"),
        );
        let (mut socket, response) =
            tungstenite::connect(request).map_err(|e| format!("ws://{addr}: {e}"))?;
        let protocol = response.headers().get("sec-websocket-protocol");
        if protocol.and_then(|p| p.to_str().ok()) != Some("foxglove.sdk.v1") {
            return Err(format!("ws://{addr}: no foxglove.sdk.v1 ({protocol:?})"));
        }
        if let MaybeTlsStream::Plain(s) = socket.get_mut() {
            let _ = s.set_read_timeout(Some(READ_TIMEOUT));
        }
        Ok(Client {
            socket,
            subscriptions: BTreeMap::new(),
            subscribed: BTreeSet::new(),
            last: None,
        })
    }

    /// The next event; `None` once the server has closed the connection (or it failed).
    pub fn read(&mut self) -> Option<Event<'_>> {
        let message = match self.socket.read() {
            Ok(m) => m,
            Err(tungstenite::Error::Io(e))
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                return Some(Event::Idle);
            }
            Err(_) => return None,
        };
        match &message {
            Message::Text(text) => {
                let Ok(v) = serde_json::from_str::<Value>(text) else {
                    return Some(Event::Idle);
                };
                if v["op"] != "advertise" {
                    return Some(Event::Idle);
                }
                let mut subscribe = Vec::new();
                for c in v["channels"].as_array().into_iter().flatten() {
                    let Some(channel) = advertised(c) else {
                        continue;
                    };
                    if !self.subscribed.insert(channel.id) {
                        continue;
                    }
                    let sub = self.subscriptions.len() as u32 + 1;
                    subscribe.push(json!({"id": sub, "channelId": channel.id}));
                    self.subscriptions.insert(sub, channel);
                }
                if subscribe.is_empty() {
                    return Some(Event::Idle);
                }
                let op = json!({"op": "subscribe", "subscriptions": subscribe});
                self.socket.send(Message::text(op.to_string())).ok()?;
                Some(Event::Advertised(subscribe.len()))
            }
            // Opcode 1 (message data): subscription id u32, log time u64, payload.
            Message::Binary(bytes) if bytes.len() >= 13 && bytes[0] == 1 => {
                let sub = u32::from_le_bytes([bytes[1], bytes[2], bytes[3], bytes[4]]);
                if !self.subscriptions.contains_key(&sub) {
                    return Some(Event::Idle);
                }
                self.last = Some(message);
                let Some(Message::Binary(bytes)) = &self.last else {
                    unreachable!("just stored");
                };
                let mut log_time = [0u8; 8];
                log_time.copy_from_slice(&bytes[5..13]);
                Some(Event::Message {
                    channel: &self.subscriptions[&sub],
                    log_time: u64::from_le_bytes(log_time),
                    payload: &bytes[13..],
                })
            }
            _ => Some(Event::Idle),
        }
    }

    /// Every channel subscribed to so far, in the order advertised.
    pub fn channels(&self) -> impl Iterator<Item = &Channel> {
        self.subscriptions.values()
    }
}

/// A channel of an `advertise` message; `None` if a field is missing or malformed.
fn advertised(c: &Value) -> Option<Channel> {
    let text = |k: &str| c[k].as_str().map(str::to_owned);
    let schema_encoding = text("schemaEncoding").unwrap_or_default();
    let schema = c["schema"].as_str()?;
    // Text schemas (JSON Schema, ros2msg) are sent as they are; binary ones in base64.
    let schema = match schema_encoding.as_str() {
        "protobuf" | "flatbuffer" => BASE64.decode(schema).ok()?,
        _ => schema.as_bytes().to_vec(),
    };
    Some(Channel {
        id: c["id"].as_u64()?,
        topic: text("topic")?,
        encoding: text("encoding")?,
        schema_name: text("schemaName")?,
        schema_encoding,
        schema,
    })
}

/// What the `live` benchmark's client received.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ClientCounts {
    /// Message-data frames per channel topic.
    pub messages: BTreeMap<String, u64>,
    /// Payload bytes of all of them.
    pub bytes: u64,
}

/// Watches the server at `addr` until it closes; what arrived.
pub fn watch(addr: &str) -> Result<ClientCounts, String> {
    let mut client = Client::connect(addr)?;
    let mut counts = ClientCounts::default();
    while let Some(event) = client.read() {
        if let Event::Message {
            channel, payload, ..
        } = event
        {
            *counts.messages.entry(channel.topic.clone()).or_default() += 1;
            counts.bytes += payload.len() as u64;
        }
    }
    Ok(counts)
}
