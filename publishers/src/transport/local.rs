//! In-process transport: the same calls as iceoryx2, no shared memory, deterministic FIFO delivery.
//!
//! Single-threaded by design (the lockstep executive runs every node on one thread). It keeps
//! iceoryx2's semantics where they matter to a node: per-subscriber queues of the topic's buffer
//! size with safe overflow (a full queue drops its oldest message), a history that reaches late
//! subscribers when a live publisher next sends or updates its connections, and the same
//! publisher/subscriber limits.

use std::any::Any;
use std::cell::RefCell;
use std::collections::{BTreeMap, VecDeque};
use std::rc::{Rc, Weak};

use crate::message::Message;
use crate::topic::{ServiceSizing, Topic};
use crate::transport::{Publisher, RunId, Subscriber, SubscriberStats, Transport, TransportError};

/// A set of in-process topics for one run.
pub struct LocalTransport {
    run: RunId,
    channels: RefCell<BTreeMap<&'static str, Rc<dyn Any>>>,
}

struct Channel<T> {
    sizing: ServiceSizing,
    publishers: usize,
    subscribers: Vec<Weak<RefCell<VecDeque<T>>>>,
    /// Subscribers that joined since a publisher last ran: like iceoryx2, they get the history
    /// only when a live publisher sends or updates its connections.
    joined: Vec<Weak<RefCell<VecDeque<T>>>>,
    history: VecDeque<T>,
}

impl<T: Message> Channel<T> {
    fn hand_over_history(&mut self) {
        let skip = self
            .history
            .len()
            .saturating_sub(self.sizing.subscriber_buffer);
        for queue in self.joined.drain(..).filter_map(|q| q.upgrade()) {
            queue
                .borrow_mut()
                .extend(self.history.iter().skip(skip).copied());
        }
    }

    fn deliver(&mut self, msg: &T) {
        self.hand_over_history();
        let cap = self.sizing.subscriber_buffer;
        self.subscribers.retain(|q| q.strong_count() > 0);
        for queue in self.subscribers.iter().filter_map(Weak::upgrade) {
            let mut queue = queue.borrow_mut();
            if queue.len() == cap {
                queue.pop_front();
            }
            queue.push_back(*msg);
        }
        if self.sizing.history > 0 {
            if self.history.len() == self.sizing.history {
                self.history.pop_front();
            }
            self.history.push_back(*msg);
        }
    }
}

impl LocalTransport {
    /// An empty set of topics.
    pub fn new(run: &RunId) -> Self {
        LocalTransport {
            run: run.clone(),
            channels: RefCell::new(BTreeMap::new()),
        }
    }

    fn channel<T: Message>(
        &self,
        topic: &Topic<T>,
    ) -> Result<Rc<RefCell<Channel<T>>>, TransportError> {
        let mut channels = self.channels.borrow_mut();
        let entry = channels.entry(topic.name).or_insert_with(|| {
            Rc::new(RefCell::new(Channel::<T> {
                sizing: topic.sizing,
                publishers: 0,
                subscribers: Vec::new(),
                joined: Vec::new(),
                history: VecDeque::with_capacity(topic.sizing.history),
            }))
        });
        Rc::clone(entry)
            .downcast::<RefCell<Channel<T>>>()
            .map_err(|_| TransportError::IncompatibleType {
                service: self.run.service_name(topic.name),
            })
    }
}

impl Transport for LocalTransport {
    type Publisher<T: Message> = LocalPublisher<T>;
    type Subscriber<T: Message> = LocalSubscriber<T>;

    fn publisher<T: Message>(&self, topic: Topic<T>) -> Result<LocalPublisher<T>, TransportError> {
        let channel = self.channel(&topic)?;
        {
            let mut c = channel.borrow_mut();
            if c.publishers == c.sizing.max_publishers {
                return Err(TransportError::Limit {
                    service: self.run.service_name(topic.name),
                    limit: "max_publishers",
                    max: c.sizing.max_publishers,
                });
            }
            c.publishers += 1;
        }
        Ok(LocalPublisher {
            channel,
            scratch: bytemuck::zeroed_box(),
        })
    }

    fn subscriber<T: Message>(
        &self,
        topic: Topic<T>,
    ) -> Result<LocalSubscriber<T>, TransportError> {
        let channel = self.channel(&topic)?;
        let queue = {
            let mut c = channel.borrow_mut();
            c.subscribers.retain(|q| q.strong_count() > 0);
            if c.subscribers.len() == c.sizing.max_subscribers {
                return Err(TransportError::Limit {
                    service: self.run.service_name(topic.name),
                    limit: "max_subscribers",
                    max: c.sizing.max_subscribers,
                });
            }
            let queue = Rc::new(RefCell::new(VecDeque::with_capacity(
                c.sizing.subscriber_buffer,
            )));
            c.subscribers.push(Rc::downgrade(&queue));
            c.joined.push(Rc::downgrade(&queue));
            queue
        };
        Ok(LocalSubscriber {
            queue,
            stats: SubscriberStats::default(),
        })
    }
}

/// Publisher on an in-process topic.
pub struct LocalPublisher<T: Message> {
    channel: Rc<RefCell<Channel<T>>>,
    scratch: Box<T>,
}

impl<T: Message> Publisher<T> for LocalPublisher<T> {
    fn send(&mut self, msg: &T) -> Result<(), TransportError> {
        self.channel.borrow_mut().deliver(msg);
        Ok(())
    }

    fn send_with<F: FnOnce(&mut T)>(&mut self, fill: F) -> Result<(), TransportError> {
        bytemuck::bytes_of_mut(&mut *self.scratch).fill(0);
        fill(&mut self.scratch);
        self.channel.borrow_mut().deliver(&self.scratch);
        Ok(())
    }

    fn update_connections(&mut self) -> Result<(), TransportError> {
        self.channel.borrow_mut().hand_over_history();
        Ok(())
    }
}

impl<T: Message> Drop for LocalPublisher<T> {
    /// History lives in the publishers, as in iceoryx2: it goes when the last one does.
    fn drop(&mut self) {
        let mut c = self.channel.borrow_mut();
        c.publishers -= 1;
        if c.publishers == 0 {
            c.history.clear();
        }
    }
}

/// Subscriber on an in-process topic.
pub struct LocalSubscriber<T: Message> {
    queue: Rc<RefCell<VecDeque<T>>>,
    stats: SubscriberStats,
}

impl<T: Message> Subscriber<T> for LocalSubscriber<T> {
    fn recv_with<R, F: FnOnce(&T) -> R>(&mut self, read: F) -> Result<Option<R>, TransportError> {
        loop {
            // Pop before reading, so `read` may publish on this same topic without a borrow clash.
            let Some(msg) = self.queue.borrow_mut().pop_front() else {
                return Ok(None);
            };
            if self.stats.admit(&msg) {
                return Ok(Some(read(&msg)));
            }
        }
    }

    fn stats(&self) -> &SubscriberStats {
        &self.stats
    }
}
