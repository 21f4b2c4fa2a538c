//! DDS on loopback for the ROS 2 tests: nodes on private domain ids, ROS's default QoS.

use std::net::{IpAddr, Ipv4Addr};

use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, Name, Node, NodeName, NodeOptions, Publisher, QosProfile, Subscription};
use serde::Serialize;
use serde::de::DeserializeOwned;
use vltgs_husky::ros2::message_type_name;
use vltgs_io::RosMessage;

pub const LOOPBACK: [IpAddr; 1] = [IpAddr::V4(Ipv4Addr::LOCALHOST)];

/// A node `name` on `domain`, loopback only, without rosout or parameter services.
pub fn node(domain: u16, name: &str) -> Node {
    let participant = rustdds::DomainParticipantBuilder::new(domain).with_only_networks(LOOPBACK).build().unwrap();
    let context = Context::from_domain_participant(participant).unwrap();
    let options = NodeOptions::new().enable_rosout(false).start_parameter_services(false);
    context.new_node(NodeName::new("/", name).unwrap(), options).unwrap()
}

/// Volatile, keep-last 10 (ROS's defaults), reliable or best effort.
pub fn qos(reliable: bool) -> QosProfile {
    let q = QosProfile::publisher_default().durability(Durability::Volatile).history(History::KeepLast { depth: 10 });
    if reliable { q.reliability_reliable(WhenFull::DEFAULT) } else { q.reliability_best_effort() }
}

#[allow(dead_code)] // not every test binary publishes
pub fn publisher<M: RosMessage + Serialize>(node: &mut Node, topic: &str, reliable: bool) -> Publisher<M> {
    let t = node.create_topic(&Name::parse(topic).unwrap(), message_type_name::<M>(), &qos(reliable)).unwrap();
    node.create_publisher(&t, None).unwrap()
}

/// A reliable subscription to `topic`.
pub fn subscription<M: RosMessage + DeserializeOwned + 'static>(node: &mut Node, topic: &str) -> Subscription<M> {
    let t = node.create_topic(&Name::parse(topic).unwrap(), message_type_name::<M>(), &qos(true)).unwrap();
    node.create_subscription(&t, None).unwrap()
}
