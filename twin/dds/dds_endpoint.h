#pragma once
// Typed, RAII DDS writers and readers over a DdsParticipant (style.md §9). QoS comes from a named
// profile of idl/qos_profiles.xml. Readers expose a StatusCondition (data available) for a
// WaitSet (dds_waiter.h): participants never busy-wait and never do work in a listener except
// bookkeeping, which is kept in atomics (and one short mutex-guarded list of unmatched writers). Every taken sample's
// info.valid_data is checked.

#include <atomic>
#include <cstdint>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastrtps/types/TypesBase.h>
#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "twin/dds/dds_participant.h"

namespace perch::twin {

/// Liveliness and matching bookkeeping shared between a listener thread and the participant's
/// loop: atomics only, and a guard condition that wakes the loop's WaitSet on every change.
struct EndpointEvents {
  std::atomic<int> matched{0};                     ///< currently matched remote endpoints
  std::atomic<int> alive_writers{0};               ///< readers: remote writers whose liveliness holds
  std::atomic<std::uint64_t> liveliness_lost{0};   ///< readers: times a remote writer lost liveliness
  eprosima::fastdds::dds::GuardCondition changed;  ///< triggered on every change; the loop resets it
};

template <class PubSubType>
class DdsWriter {
 public:
  using Sample = typename PubSubType::type;

  /// Creates the writer of `topic_name` with the XML profile `profile` (e.g. "flight_writer").
  DdsWriter(DdsParticipant& participant, const std::string& topic_name, const std::string& profile)
      : participant_(participant) {
    auto& topic = participant.topic<PubSubType>(topic_name);
    listener_.events = &events_;
    writer_ = participant.publisher().create_datawriter_with_profile(
        &topic, profile, &listener_, eprosima::fastdds::dds::StatusMask::publication_matched());
    if (writer_ == nullptr) {
      throw std::runtime_error("DDS: cannot create writer on '" + topic_name + "' with profile '" + profile +
                               "' (is it in " + default_qos_file().string() + "?)");
    }
  }
  ~DdsWriter() {
    if (writer_ != nullptr) participant_.publisher().delete_datawriter(writer_);
  }
  DdsWriter(const DdsWriter&) = delete;
  DdsWriter& operator=(const DdsWriter&) = delete;

  /// Publishes one sample; false if DDS refused it (e.g. history full past max_blocking_time).
  [[nodiscard]] bool write(const Sample& sample) { return writer_->write(const_cast<Sample*>(&sample)); }
  [[nodiscard]] int matched_readers() const { return events_.matched.load(); }
  /// Wakes a WaitSet whenever the number of matched readers changes.
  [[nodiscard]] eprosima::fastdds::dds::GuardCondition& events_condition() { return events_.changed; }
  [[nodiscard]] eprosima::fastdds::dds::DataWriter& raw() { return *writer_; }

 private:
  struct Listener : eprosima::fastdds::dds::DataWriterListener {
    EndpointEvents* events = nullptr;
    void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                                const eprosima::fastdds::dds::PublicationMatchedStatus& s) override {
      events->matched.store(s.current_count);
      events->changed.set_trigger_value(true);
    }
  };

  DdsParticipant& participant_;
  EndpointEvents events_;
  Listener listener_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

/// What DdsReader::take found.
enum class TakeResult {
  kSample,  ///< a valid sample was copied out
  kEmpty,   ///< nothing left to take
  kError,   ///< DDS returned an error (logged by the caller)
};

template <class PubSubType>
class DdsReader {
 public:
  using Sample = typename PubSubType::type;

  /// Creates the reader of `topic_name` with the XML profile `profile` (e.g. "flight_reader").
  /// Its status condition triggers on data available.
  DdsReader(DdsParticipant& participant, const std::string& topic_name, const std::string& profile)
      : participant_(participant) {
    namespace dds = eprosima::fastdds::dds;
    auto& topic = participant.topic<PubSubType>(topic_name);
    listener_.events = &events_;
    reader_ = participant.subscriber().create_datareader_with_profile(
        &topic, profile, &listener_, dds::StatusMask::subscription_matched() << dds::StatusMask::liveliness_changed());
    if (reader_ == nullptr) {
      throw std::runtime_error("DDS: cannot create reader on '" + topic_name + "' with profile '" + profile +
                               "' (is it in " + default_qos_file().string() + "?)");
    }
    if (reader_->get_statuscondition().set_enabled_statuses(dds::StatusMask::data_available()) !=
        eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      participant_.subscriber().delete_datareader(reader_);
      throw std::runtime_error("DDS: cannot enable the data-available condition on '" + topic_name + "'");
    }
  }
  ~DdsReader() {
    if (reader_ != nullptr) participant_.subscriber().delete_datareader(reader_);
  }
  DdsReader(const DdsReader&) = delete;
  DdsReader& operator=(const DdsReader&) = delete;

  /// Takes the next valid sample (samples without valid data, e.g. a writer's disposal, are
  /// skipped and counted in skipped_invalid()); `info` (if given) receives its SampleInfo (the
  /// writer's GUID: sample_identity.writer_guid()).
  [[nodiscard]] TakeResult take(Sample& out, eprosima::fastdds::dds::SampleInfo* info = nullptr) {
    namespace dds = eprosima::fastdds::dds;
    dds::SampleInfo local;
    dds::SampleInfo& i = info != nullptr ? *info : local;
    for (;;) {
      const auto rc = reader_->take_next_sample(&out, &i);
      if (rc == eprosima::fastrtps::types::ReturnCode_t::RETCODE_NO_DATA) return TakeResult::kEmpty;
      if (rc != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) return TakeResult::kError;
      if (i.valid_data) return TakeResult::kSample;
      ++skipped_invalid_;
    }
  }

  /// From now on, remember the writers that unmatch (take_unmatched_writers()); off by default so
  /// that readers nobody asks keep no list.
  void track_unmatched_writers() { listener_.track_unmatched.store(true); }
  /// The participants (GUID prefixes) of the writers that unmatched since the last call: a peer
  /// that left, was killed (its lease expired) or deleted the writer. Samples it wrote before
  /// may still be waiting in the reader.
  [[nodiscard]] std::vector<eprosima::fastrtps::rtps::GuidPrefix_t> take_unmatched_writers() {
    std::lock_guard<std::mutex> lock(listener_.unmatched_mutex);
    return std::exchange(listener_.unmatched, {});
  }

  /// Triggers while samples are waiting (attach it to a WaitSet).
  [[nodiscard]] eprosima::fastdds::dds::StatusCondition& data_condition() { return reader_->get_statuscondition(); }
  /// Wakes a WaitSet when matching or a writer's liveliness changes.
  [[nodiscard]] eprosima::fastdds::dds::GuardCondition& events_condition() { return events_.changed; }
  [[nodiscard]] int matched_writers() const { return events_.matched.load(); }
  [[nodiscard]] int alive_writers() const { return events_.alive_writers.load(); }
  [[nodiscard]] std::uint64_t liveliness_lost() const { return events_.liveliness_lost.load(); }
  [[nodiscard]] std::uint64_t skipped_invalid() const { return skipped_invalid_; }
  [[nodiscard]] eprosima::fastdds::dds::DataReader& raw() { return *reader_; }

 private:
  struct Listener : eprosima::fastdds::dds::DataReaderListener {
    EndpointEvents* events = nullptr;
    std::atomic<bool> track_unmatched{false};
    std::mutex unmatched_mutex;                                     // guards `unmatched` (listener vs loop)
    std::vector<eprosima::fastrtps::rtps::GuidPrefix_t> unmatched;  // since the last take_unmatched_writers()
    void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                                 const eprosima::fastdds::dds::SubscriptionMatchedStatus& s) override {
      if (s.current_count_change < 0 && track_unmatched.load()) {
        eprosima::fastrtps::rtps::GUID_t guid;
        eprosima::fastrtps::rtps::iHandle2GUID(guid, s.last_publication_handle);
        std::lock_guard<std::mutex> lock(unmatched_mutex);
        unmatched.push_back(guid.guidPrefix);
      }
      events->matched.store(s.current_count);
      events->changed.set_trigger_value(true);
    }
    void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                               const eprosima::fastdds::dds::LivelinessChangedStatus& s) override {
      events->alive_writers.store(s.alive_count);
      if (s.not_alive_count_change > 0) events->liveliness_lost.fetch_add(s.not_alive_count_change);
      events->changed.set_trigger_value(true);
    }
  };

  DdsParticipant& participant_;
  EndpointEvents events_;
  Listener listener_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::uint64_t skipped_invalid_ = 0;
};

}  // namespace perch::twin
