//! Recording swivel's own messages: register a [`Topic`] and record a [`Message`] by its header.

use std::io::{Seek, Write};

use crate::message::Message;
use crate::recorder::{RecorderProducer, RecordingError, RecordingWriter, TopicId};
use crate::topic::Topic;

impl<W: Write + Seek> RecordingWriter<W> {
    /// Registers `topic` under its name, with its message type's name and size.
    pub fn add_message_topic<T: Message>(
        &mut self,
        topic: &Topic<T>,
    ) -> Result<TopicId, RecordingError> {
        self.add_topic(topic.name, T::TYPE_NAME, std::mem::size_of::<T>())
    }

    /// Records `msg` with its own stamp and sequence number.
    pub fn write_message<T: Message>(
        &mut self,
        id: TopicId,
        msg: &T,
    ) -> Result<(), RecordingError> {
        let h = msg.header();
        self.write(id, h.stamp_ns, h.seq, msg.as_bytes())
    }
}

impl RecorderProducer {
    /// Queues `msg` with its own stamp and sequence number; false (and counted) if the ring is full.
    pub fn push_message<T: Message>(&mut self, id: TopicId, msg: &T) -> bool {
        let h = msg.header();
        self.push(id, h.stamp_ns, h.seq, msg.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use std::io::Cursor;

    use crate::msg::control::MotorCommand;
    use crate::recorder::{RecordingEnd, read_recording};
    use crate::topic;
    use crate::{Header, Message};

    #[test]
    fn messages_are_recorded_with_their_header() {
        let mut w = crate::recorder::RecordingWriter::new(Cursor::new(Vec::new())).unwrap();
        let id = w.add_message_topic(&topic::CMD_MOTORS).unwrap();
        let cmd = MotorCommand {
            header: Header {
                stamp_ns: 42,
                seq: 7,
            },
            wheel_rates: [1.0, -2.0, 3.0],
            joint_rate: 0.5,
            source_stamp_ns: 40,
        };
        w.write_message(id, &cmd).unwrap();
        let bytes = w.finish().unwrap().into_inner();
        let rec = read_recording(&bytes);
        assert_eq!(rec.end, RecordingEnd::Complete);
        let m = &rec.messages[0];
        assert_eq!(
            (m.topic.as_str(), m.type_name.as_str()),
            ("cmd/motors", MotorCommand::TYPE_NAME)
        );
        assert_eq!((m.stamp_ns, m.seq), (42, 7));
        assert_eq!(m.payload, cmd.as_bytes());
    }
}
