// A participant that writes bytes no Pursuit type would (a boolean octet of 2, a bad encapsulation
// header) must not end a DdsBus reader: Fast CDR throws on them, and Fast DDS 2.9 neither catches
// nor reports it. Found by the wire fuzz target (tests/fuzz/wire_fuzz.cpp).
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "bus/dds/convert.hpp"
#include "bus/dds/dds_bus.hpp"
#include "pursuitPubSubTypes.h"
#include "tests/dds/samples.hpp"

namespace pursuit::bus {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;
using eprosima::fastrtps::types::ReturnCode_t;
using namespace testing;

// A type under RoundResult's name whose samples are raw payload bytes (a std::string).
class RawRoundResultType final : public fdds::TopicDataType {
 public:
  RawRoundResultType() {
    setName(wire::RoundResultPubSubType().getName());
    m_typeSize = wire::RoundResultPubSubType().m_typeSize;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, SerializedPayload_t* payload) override {
    const std::string& bytes = *static_cast<std::string*>(data);
    if (bytes.size() > payload->max_size) return false;
    std::memcpy(payload->data, bytes.data(), bytes.size());
    payload->length = static_cast<uint32_t>(bytes.size());
    return true;
  }
  bool deserialize(SerializedPayload_t*, void*) override { return false; }
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] { return static_cast<uint32_t>(static_cast<std::string*>(data)->size()); };
  }
  void* createData() override { return new std::string(); }
  void deleteData(void* data) override { delete static_cast<std::string*>(data); }
  bool getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) override { return false; }
};

// The bytes DdsBus would send for `m`.
std::string serialized(const RoundResult& m) {
  wire::RoundResult w;
  to_wire(m, &w);
  wire::RoundResultPubSubType type;
  SerializedPayload_t payload(type.m_typeSize);
  EXPECT_TRUE(type.serialize(&w, &payload));
  return std::string(reinterpret_cast<const char*>(payload.data), payload.length);
}

TEST(MalformedSampleTest, UndecodableSamplesAreCountedAndNeverDelivered) {
  const int domain = random_domain();
  DdsOptions o;
  o.domain = domain;
  o.self_id = 1;
  DdsBus chaser(o);
  std::vector<RoundResult> got;
  chaser.subscribe([&](const RoundResult& m) { got.push_back(m); });

  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipant* rogue = factory->create_participant(domain, fdds::PARTICIPANT_QOS_DEFAULT);
  ASSERT_NE(rogue, nullptr);
  fdds::TypeSupport type(new RawRoundResultType());
  ASSERT_EQ(type.register_type(rogue), ReturnCode_t::RETCODE_OK);
  fdds::Topic* topic = rogue->create_topic(topic_name(Topic::kRound, 0), type.get_type_name(),
                                           fdds::TOPIC_QOS_DEFAULT);
  fdds::Publisher* publisher = rogue->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  wq.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  fdds::DataWriter* writer = publisher->create_datawriter(topic, wq);
  ASSERT_NE(writer, nullptr);

  const Nanos end = chaser.now() + 10000 * kMillis;
  auto matched = [&] {
    fdds::PublicationMatchedStatus s;
    writer->get_publication_matched_status(s);
    return s.current_count >= 1;
  };
  chaser.spin([&] { return matched() || chaser.now() > end; });
  ASSERT_TRUE(matched());
  // The writer has matched the reader; give the reader the same time to match the writer.
  const Nanos settled = chaser.now() + 500 * kMillis;
  chaser.spin([&] { return chaser.now() > settled; });

  // Good samples of rounds 1, 2, 3 between bad ones (Fast DDS skips a bad one within the take
  // that returns the next good one): each bad one is counted, no good one is lost.
  RoundResult good = sample_round();
  std::vector<std::string> bytes;
  for (uint32_t round = 1; round <= 3; ++round) {
    good.round = round;
    bytes.push_back(serialized(good));
    if (round == 1) {
      bytes.push_back(serialized(good));
      bytes.back()[4 + 8 + 4] = 2;  // after the encapsulation, experiment id and round: `captured`
    } else if (round == 2) {
      bytes.push_back(serialized(good));
      bytes.back()[1] = 0x0b;  // no such encapsulation kind
    } else {
      bytes.push_back(serialized(good));
      bytes.back()[4 + 8 + 4] = 7;  // a bad one last: no good one follows in its take
    }
  }
  for (std::string& b : bytes) ASSERT_TRUE(writer->write(&b));

  chaser.spin([&] {
    return (got.size() >= 3 && chaser.counters().rejected_total() >= 3) || chaser.now() > end;
  });
  std::string rounds;
  for (const RoundResult& r : got) rounds += std::to_string(r.round) + " ";
  ASSERT_EQ(got.size(), 3u) << "rounds " << rounds << "; rejected " << chaser.counters().rejected_total();
  EXPECT_EQ(diff(got[2], good), "");
  EXPECT_EQ(chaser.counters().rejected(Reject::kOutOfRange), 3u);
  EXPECT_EQ(chaser.counters().rejected_total(), 3u);

  publisher->delete_datawriter(writer);
  rogue->delete_publisher(publisher);
  rogue->delete_topic(topic);
  factory->delete_participant(rogue);
}

}  // namespace
}  // namespace pursuit::bus
