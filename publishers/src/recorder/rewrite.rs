//! A recording written anew from messages read back (filtered, edited or cut), with fresh chunk
//! checksums: for tools and tests that derive one recording from another.

use std::collections::BTreeMap;
use std::io::Cursor;

use super::{RecordedMessage, RecordingError, RecordingWriter};

/// The bytes of a recording holding `messages` in their order; each topic is registered with
/// its type and payload size on its first message.
pub fn write_messages<'a>(
    messages: impl IntoIterator<Item = &'a RecordedMessage>,
) -> Result<Vec<u8>, RecordingError> {
    let mut w = RecordingWriter::new(Cursor::new(Vec::new()))?;
    let mut ids = BTreeMap::new();
    for m in messages {
        let id = match ids.get(&m.topic) {
            Some(&id) => id,
            None => {
                let id = w.add_topic(&m.topic, &m.type_name, m.payload.len())?;
                ids.insert(m.topic.clone(), id);
                id
            }
        };
        w.write(id, m.stamp_ns, m.seq, &m.payload)?;
    }
    Ok(w.finish()?.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recorder::{RecordingEnd, read_recording};

    #[test]
    fn messages_written_anew_read_back_equal() {
        let messages: Vec<RecordedMessage> = (0..50u64)
            .map(|k| RecordedMessage {
                topic: if k % 3 == 0 { "a" } else { "b" }.to_owned(),
                type_name: if k % 3 == 0 { "A" } else { "B" }.to_owned(),
                stamp_ns: 1000 * k,
                seq: k,
                payload: vec![k as u8; if k % 3 == 0 { 8 } else { 24 }],
            })
            .collect();
        let r = read_recording(&write_messages(&messages).unwrap());
        assert_eq!(r.end, RecordingEnd::Complete);
        assert_eq!(r.messages, messages);
    }
}
