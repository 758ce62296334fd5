#pragma once
// Bus: one participant (from the factory), its publisher and subscriber, and typed
// writers/readers for the swarm topics of topics.hpp. Follows the Fast DDS examples'
// order: participant -> type -> topic -> publisher/subscriber -> writer/reader; teardown in
// reverse (destroyParticipant deletes contained entities).
//
// Reader callbacks run on a Fast DDS listener thread: the caller synchronises.
#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "swarm_dds/participant_factory.hpp"
#include "swarm_dds/topics.hpp"

namespace swarm_dds {

namespace dds = eprosima::fastdds::dds;

/// Polls `done` every 2 ms until it holds (true) or `timeout` passes (false): the matching
/// waits of Writer and Reader.
template <class Pred>
bool waitUntil(Pred done, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

template <class T>
class Writer {
 public:
  explicit Writer(dds::DataWriter* w) : writer_(w) {}
  /// Publishes one sample; false when DDS refused it (e.g. history full and blocking timed out).
  bool write(const T& sample) { return writer_->write(const_cast<T*>(&sample)); }
  /// Number of matched readers right now.
  int matched() const {
    dds::PublicationMatchedStatus st;
    writer_->get_publication_matched_status(st);
    return st.current_count;
  }
  /// Waits until at least `n` readers matched; false on timeout.
  bool waitMatched(int n, std::chrono::milliseconds timeout) const {
    return waitUntil([this, n] { return matched() >= n; }, timeout);
  }
  dds::DataWriter* raw() const { return writer_; }

 private:
  dds::DataWriter* writer_;
};

template <class T>
class Reader : public dds::DataReaderListener {
 public:
  using Callback = std::function<void(const T&, const dds::SampleInfo&)>;
  using DeadlineCallback = std::function<void(const dds::InstanceHandle_t&)>;

  explicit Reader(Callback cb, DeadlineCallback on_deadline = {})
      : cb_(std::move(cb)), on_deadline_(std::move(on_deadline)) {}

  void on_data_available(dds::DataReader* reader) override {
    T sample;
    dds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) {
        received_.fetch_add(1, std::memory_order_relaxed);
        if (cb_) cb_(sample, info);
      }
    }
  }
  void on_subscription_matched(dds::DataReader*,
                               const dds::SubscriptionMatchedStatus& st) override {
    matched_.store(st.current_count, std::memory_order_relaxed);
  }
  void on_requested_deadline_missed(dds::DataReader*,
                                    const dds::RequestedDeadlineMissedStatus& st) override {
    if (on_deadline_) on_deadline_(st.last_instance_handle);
  }
  int matched() const { return matched_.load(std::memory_order_relaxed); }
  long received() const { return received_.load(std::memory_order_relaxed); }
  bool waitMatched(int n, std::chrono::milliseconds timeout) const {
    return waitUntil([this, n] { return matched() >= n; }, timeout);
  }
  dds::DataReader* raw() const { return reader_; }
  void attach(dds::DataReader* r) { reader_ = r; }

 private:
  Callback cb_;
  DeadlineCallback on_deadline_;
  dds::DataReader* reader_ = nullptr;
  std::atomic<int> matched_{0};
  std::atomic<long> received_{0};
};

class Bus {
 public:
  explicit Bus(const ParticipantOptions& opts) : participant_(createParticipant(opts)) {
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (publisher_ == nullptr || subscriber_ == nullptr) {
      destroyParticipant(participant_);
      throw std::runtime_error("cannot create DDS publisher/subscriber");
    }
  }
  ~Bus() {
    // Readers' listeners must outlive their DataReaders: delete DDS entities first.
    destroyParticipant(participant_);
  }
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  /// A writer on T's topic with T's QoS (topics.hpp); `readers`: expected reader count.
  template <class T>
  std::unique_ptr<Writer<T>> writer(int readers = 0) {
    dds::Topic* t = topic<T>();
    dds::DataWriter* w =
        publisher_->create_datawriter(t, writerQos(TopicTraits<T>::kKind, readers));
    if (w == nullptr)
      throw std::runtime_error(std::string("cannot create writer on ") + t->get_name());
    return std::make_unique<Writer<T>>(w);
  }

  /// A reader on T's topic; `cb` runs for every valid sample on a DDS thread. With
  /// `on_deadline` the reader requests the topic's deadline and reports each miss to it.
  template <class T>
  std::unique_ptr<Reader<T>> reader(typename Reader<T>::Callback cb,
                                    typename Reader<T>::DeadlineCallback on_deadline = {}) {
    const bool watch_deadline = static_cast<bool>(on_deadline);
    return makeReader<T>(std::move(cb), std::move(on_deadline),
                         readerQos(TopicTraits<T>::kKind, watch_deadline));
  }

  /// An observer's reader on T's topic (observerReaderQos: best effort, keep last 1): for
  /// monitors that must not load the writers; `cb` as for reader().
  template <class T>
  std::unique_ptr<Reader<T>> observer(typename Reader<T>::Callback cb) {
    return makeReader<T>(std::move(cb), {}, observerReaderQos(TopicTraits<T>::kKind));
  }

  dds::DomainParticipant* participant() const { return participant_; }

 private:
  template <class T>
  std::unique_ptr<Reader<T>> makeReader(typename Reader<T>::Callback cb,
                                        typename Reader<T>::DeadlineCallback on_deadline,
                                        const dds::DataReaderQos& qos) {
    dds::Topic* t = topic<T>();
    auto r = std::make_unique<Reader<T>>(std::move(cb), std::move(on_deadline));
    dds::DataReader* dr = subscriber_->create_datareader(t, qos, r.get(), dds::StatusMask::all());
    if (dr == nullptr)
      throw std::runtime_error(std::string("cannot create reader on ") + t->get_name());
    r->attach(dr);
    return r;
  }

  template <class T>
  dds::Topic* topic() {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string name = TopicTraits<T>::kName;
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    dds::TypeSupport type(new typename TopicTraits<T>::PubSub());
    type.register_type(participant_);
    dds::Topic* t = participant_->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw std::runtime_error("cannot create topic " + name);
    topics_.emplace(name, t);
    return t;
  }

  dds::DomainParticipant* participant_;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, dds::Topic*> topics_;
};

}  // namespace swarm_dds
