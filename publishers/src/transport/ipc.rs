//! iceoryx2 publish-subscribe between processes: loan → write in place → send; the subscriber reads
//! the sample in shared memory.

use iceoryx2::port::publisher::{Publisher as IoxPublisher, PublisherCreateError};
use iceoryx2::port::subscriber::{Subscriber as IoxSubscriber, SubscriberCreateError};
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use iceoryx2::service::builder::publish_subscribe::{
    PublishSubscribeCreateError, PublishSubscribeOpenError, PublishSubscribeOpenOrCreateError,
};
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;

use crate::message::Message;
use crate::topic::{ServiceSizing, Topic};
use crate::transport::{Publisher, RunId, Subscriber, SubscriberStats, Transport, TransportError};

/// An iceoryx2 node of one process, creating ports on the services of one run.
///
/// Not `Send`: iceoryx2's `ipc` ports live on the thread that made them (the real-time thread makes
/// its own).
pub struct IpcTransport {
    node: Node<ipc::Service>,
    run: RunId,
}

impl IpcTransport {
    /// A node named `node_name` (e.g. `swivel-rt`) for run `run`.
    ///
    /// Signal handling is left to the application, and iceoryx2's own log is limited to errors
    /// unless `IOX2_LOG_LEVEL` says otherwise. Creating the node also cleans up nodes of processes
    /// that died (iceoryx2's default), so a restarted process can reopen its services.
    pub fn new(run: &RunId, node_name: &str) -> Result<Self, TransportError> {
        set_log_level_from_env_or(LogLevel::Error);
        let fail = |reason: String| TransportError::Node {
            node: node_name.to_owned(),
            reason,
        };
        let name = NodeName::new(node_name).map_err(|e| fail(format!("{e:?}")))?;
        let config = run_config(run).map_err(fail)?;
        let node = NodeBuilder::new()
            .name(&name)
            .config(&config)
            .signal_handling_mode(SignalHandlingMode::Disabled)
            .create::<ipc::Service>()
            .map_err(|e| fail(format!("{e:?}")))?;
        // iceoryx2 makes some of a node's files readable by others (the `.global_mgmt` segment
        // 0666): a run's files are the owner's only.
        crate::transport::run_files::restrict_run_files(run)
            .map_err(|e| fail(format!("cannot make the run's files owner-only: {e}")))?;
        crate::transport::run_files::watch_for_orphaning(run);
        Ok(IpcTransport {
            node,
            run: run.clone(),
        })
    }

    /// The run this transport's services belong to.
    pub fn run(&self) -> &RunId {
        &self.run
    }

    /// The iceoryx2 node, for the services that are not publish-subscribe (the lockstep barrier's
    /// wake-up events).
    pub(crate) fn node(&self) -> &Node<ipc::Service> {
        &self.node
    }

    fn service<T: Message>(
        &self,
        topic: &Topic<T>,
    ) -> Result<(String, PortFactory<ipc::Service, T, ()>), TransportError> {
        let service = self.run.service_name(topic.name);
        let name = ServiceName::new(&service).map_err(|e| TransportError::Service {
            service: service.clone(),
            reason: format!("{e:?}"),
        })?;
        let s = topic.sizing;
        let factory = self
            .node
            .service_builder(&name)
            .publish_subscribe::<T>()
            .max_publishers(s.max_publishers)
            .max_subscribers(s.max_subscribers)
            .history_size(s.history)
            .subscriber_max_buffer_size(s.subscriber_buffer)
            .subscriber_max_borrowed_samples(s.subscriber_borrowed)
            .enable_safe_overflow(true)
            .open_or_create()
            .map_err(|e| service_error(&service, &s, e))?;
        Ok((service, factory))
    }
}

/// The file-name prefix of every shared-memory and iceoryx2 file a run creates: `swivel_<run-id>_`.
pub fn run_file_prefix(run: &RunId) -> String {
    format!("swivel_{}_", run.as_str())
}

/// iceoryx2's configuration for one run: its default settings with the run's own file prefix, so
/// that everything a run leaves in `/dev/shm` and iceoryx2's directory is recognisable (cleanup,
/// permission checks) and two runs share no management segment.
fn run_config(run: &RunId) -> Result<Config, String> {
    let mut config = Config::default();
    config.global.prefix =
        FileName::new(run_file_prefix(run).as_bytes()).map_err(|e| format!("run prefix: {e:?}"))?;
    Ok(config)
}

fn service_error(
    service: &str,
    s: &ServiceSizing,
    e: PublishSubscribeOpenOrCreateError,
) -> TransportError {
    use PublishSubscribeOpenError as O;
    let service = service.to_owned();
    let limit = |limit, max| TransportError::Limit {
        service: service.clone(),
        limit,
        max,
    };
    match e {
        PublishSubscribeOpenOrCreateError::PublishSubscribeOpenError(o) => match o {
            O::IncompatibleTypes => TransportError::IncompatibleType { service },
            O::DoesNotSupportRequestedAmountOfPublishers => {
                limit("max_publishers", s.max_publishers)
            }
            O::DoesNotSupportRequestedAmountOfSubscribers => {
                limit("max_subscribers", s.max_subscribers)
            }
            O::DoesNotSupportRequestedMinBufferSize => {
                limit("subscriber_buffer", s.subscriber_buffer)
            }
            O::DoesNotSupportRequestedMinHistorySize => limit("history", s.history),
            O::DoesNotSupportRequestedMinSubscriberBorrowedSamples => {
                limit("subscriber_borrowed", s.subscriber_borrowed)
            }
            O::ExceedsMaxNumberOfNodes => limit("max_nodes", 0),
            other => TransportError::Service {
                service,
                reason: format!("{other:?}"),
            },
        },
        PublishSubscribeOpenOrCreateError::PublishSubscribeCreateError(
            PublishSubscribeCreateError::SubscriberBufferMustBeLargerThanHistorySize,
        ) => limit("subscriber_buffer", s.subscriber_buffer),
        other => TransportError::Service {
            service,
            reason: format!("{other:?}"),
        },
    }
}

impl Transport for IpcTransport {
    type Publisher<T: Message> = IpcPublisher<T>;
    type Subscriber<T: Message> = IpcSubscriber<T>;

    fn publisher<T: Message>(&self, topic: Topic<T>) -> Result<IpcPublisher<T>, TransportError> {
        let (service, factory) = self.service(&topic)?;
        let publisher = factory
            .publisher_builder()
            .max_loaned_samples(topic.sizing.publisher_loaned)
            .create()
            .map_err(|e| match e {
                PublisherCreateError::ExceedsMaxSupportedPublishers => TransportError::Limit {
                    service: service.clone(),
                    limit: "max_publishers",
                    max: topic.sizing.max_publishers,
                },
                PublisherCreateError::UnableToCreateDataSegment => TransportError::SharedMemory {
                    service: service.clone(),
                    bytes: topic.info().payload_bytes_per_publisher(),
                },
                other => TransportError::Port {
                    service: service.clone(),
                    reason: format!("{other:?}"),
                },
            })?;
        // Connect now rather than lazily on the first send, so a message sent right after start-up
        // reaches subscribers that already exist.
        publisher
            .update_connections()
            .map_err(|e| TransportError::Port {
                service: service.clone(),
                reason: format!("{e:?}"),
            })?;
        Ok(IpcPublisher {
            publisher,
            _factory: factory,
            service,
        })
    }

    fn subscriber<T: Message>(&self, topic: Topic<T>) -> Result<IpcSubscriber<T>, TransportError> {
        let (service, factory) = self.service(&topic)?;
        let subscriber = factory
            .subscriber_builder()
            .buffer_size(topic.sizing.subscriber_buffer)
            .create()
            .map_err(|e| match e {
                SubscriberCreateError::ExceedsMaxSupportedSubscribers => TransportError::Limit {
                    service: service.clone(),
                    limit: "max_subscribers",
                    max: topic.sizing.max_subscribers,
                },
                other => TransportError::Port {
                    service: service.clone(),
                    reason: format!("{other:?}"),
                },
            })?;
        Ok(IpcSubscriber {
            subscriber,
            _factory: factory,
            service,
            stats: SubscriberStats::default(),
        })
    }
}

/// Publisher on an iceoryx2 service.
pub struct IpcPublisher<T: Message> {
    publisher: IoxPublisher<ipc::Service, T, ()>,
    _factory: PortFactory<ipc::Service, T, ()>,
    service: String,
}

impl<T: Message> IpcPublisher<T> {
    fn send_error(&self, reason: impl std::fmt::Debug) -> TransportError {
        TransportError::Send {
            service: self.service.clone(),
            reason: format!("{reason:?}"),
        }
    }

    /// The full service name, `swivel/<run-id>/<topic>`.
    pub fn service(&self) -> &str {
        &self.service
    }
}

impl<T: Message> Publisher<T> for IpcPublisher<T> {
    fn send(&mut self, msg: &T) -> Result<(), TransportError> {
        let sample = self
            .publisher
            .loan_uninit()
            .map_err(|e| self.send_error(e))?;
        sample
            .write_payload(*msg)
            .send()
            .map_err(|e| self.send_error(e))?;
        Ok(())
    }

    fn send_with<F: FnOnce(&mut T)>(&mut self, fill: F) -> Result<(), TransportError> {
        let mut sample = self
            .publisher
            .loan_uninit()
            .map_err(|e| self.send_error(e))?;
        // Zero the sample first: every byte of a Pod message is then defined, and unused capacity
        // is deterministic, which byte-exact recording relies on.
        sample.payload_mut().write(bytemuck::Zeroable::zeroed());
        // SAFETY: the payload was fully initialised by the write above.
        let mut sample = unsafe { sample.assume_init() };
        fill(sample.payload_mut());
        sample.send().map_err(|e| self.send_error(e))?;
        Ok(())
    }

    fn update_connections(&mut self) -> Result<(), TransportError> {
        self.publisher
            .update_connections()
            .map_err(|e| self.send_error(e))
    }
}

/// Subscriber on an iceoryx2 service.
pub struct IpcSubscriber<T: Message> {
    subscriber: IoxSubscriber<ipc::Service, T, ()>,
    _factory: PortFactory<ipc::Service, T, ()>,
    service: String,
    stats: SubscriberStats,
}

impl<T: Message> IpcSubscriber<T> {
    /// The full service name, `swivel/<run-id>/<topic>`.
    pub fn service(&self) -> &str {
        &self.service
    }
}

impl<T: Message> Subscriber<T> for IpcSubscriber<T> {
    fn recv_with<R, F: FnOnce(&T) -> R>(&mut self, read: F) -> Result<Option<R>, TransportError> {
        loop {
            let sample = self
                .subscriber
                .receive()
                .map_err(|e| TransportError::Receive {
                    service: self.service.clone(),
                    reason: format!("{e:?}"),
                })?;
            let Some(sample) = sample else {
                return Ok(None);
            };
            if self.stats.admit(sample.payload()) {
                return Ok(Some(read(sample.payload())));
            }
        }
    }

    fn stats(&self) -> &SubscriberStats {
        &self.stats
    }
}
