#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "binary_codec.hpp"  // core/src: to craft headers with valid checksums
#include "learning_test_data.hpp"
#include "motl/core/model_codec.hpp"
#include "motl/core/svm_training.hpp"
#include "motl/core/training_request_codec.hpp"

namespace motl {
namespace {

// A small model (few support vectors) keeps "every offset" and "every byte" fast.
const Model& small_model() {
  static const Model model = train_svm(test::toy_samples(40, 21), SvmOptions{}, 3);
  return model;
}

void set_u32(std::vector<std::uint8_t>& bytes, std::size_t offset, std::uint32_t v) {
  std::memcpy(bytes.data() + offset, &v, 4);
}
void reseal_header(std::vector<std::uint8_t>& bytes) {
  set_u32(bytes, 36, detail::crc32(bytes.data(), 36));
}
void reseal_payload(std::vector<std::uint8_t>& bytes) {
  set_u32(bytes, 32, detail::crc32(bytes.data() + 40, bytes.size() - 40));
  reseal_header(bytes);
}

TEST(ModelCodecTest, RoundTripGivesIdenticalPredictionsAndBytes) {
  const std::vector<std::uint8_t> bytes = serialize(small_model());
  const Model copy = deserialize(bytes);
  EXPECT_EQ(copy.iteration(), 3U);
  EXPECT_EQ(copy.support_vector_count(), small_model().support_vector_count());
  for (const Sample& s : test::toy_samples(50, 22, 1, 0.5f)) {
    EXPECT_EQ(copy.predict_probability(s.features), small_model().predict_probability(s.features));
  }
  EXPECT_EQ(serialize(copy), bytes);
}

TEST(ModelCodecTest, RefusesTheFileTruncatedAtEveryOffset) {
  const std::vector<std::uint8_t> bytes = serialize(small_model());
  for (std::size_t size = 0; size < bytes.size(); ++size) {
    const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(size));
    EXPECT_THROW(deserialize(cut), ModelFormatError) << "size " << size;
  }
  std::vector<std::uint8_t> padded = bytes;
  padded.push_back(0);
  EXPECT_THROW(deserialize(padded), ModelFormatError);
}

TEST(ModelCodecTest, RefusesEveryFlippedByte) {
  const std::vector<std::uint8_t> bytes = serialize(small_model());
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    for (std::uint8_t mask : {std::uint8_t{0x01}, std::uint8_t{0xFF}}) {
      std::vector<std::uint8_t> bad = bytes;
      bad[i] ^= mask;
      EXPECT_THROW(deserialize(bad), ModelFormatError) << "byte " << i;
    }
  }
}

TEST(ModelCodecTest, RefusesWrongMagicVersionAndFeatureDefinitionEvenWithValidChecksums) {
  const std::vector<std::uint8_t> bytes = serialize(small_model());
  auto message = [](const std::vector<std::uint8_t>& b) {
    try {
      (void)deserialize(b);
    } catch (const ModelFormatError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  std::vector<std::uint8_t> magic = bytes;
  magic[0] = 'X';
  EXPECT_NE(message(magic).find("magic"), std::string::npos);
  std::vector<std::uint8_t> version = bytes;
  set_u32(version, 8, kModelFormatVersion + 1);
  reseal_header(version);
  EXPECT_NE(message(version).find("version"), std::string::npos);
  std::vector<std::uint8_t> feature = bytes;
  set_u32(feature, 12, kFeatureDefinitionId + 1);
  reseal_header(feature);
  EXPECT_NE(message(feature).find("feature definition"), std::string::npos);
}

TEST(ModelCodecTest, RefusesAbsurdCountsAndInvalidModelsEvenWithValidChecksums) {
  const std::vector<std::uint8_t> bytes = serialize(small_model());
  // Payload offsets: 32 fixed + 2*61*4 ranges = 520: labels, 528: sv_counts.
  constexpr std::size_t kLabels = 40 + 32 + 2 * 4 * kFeatureCount;
  std::vector<std::uint8_t> counts = bytes;
  set_u32(counts, kLabels + 8, 0x7FFFFFFF);
  reseal_payload(counts);
  EXPECT_THROW(deserialize(counts), ModelFormatError);
  std::vector<std::uint8_t> negative = bytes;
  set_u32(negative, kLabels + 8, 0xFFFFFFFF);
  reseal_payload(negative);
  EXPECT_THROW(deserialize(negative), ModelFormatError);
  std::vector<std::uint8_t> labels = bytes;
  set_u32(labels, kLabels, 2);
  reseal_payload(labels);
  EXPECT_THROW(deserialize(labels), ModelFormatError);
  std::vector<std::uint8_t> gamma = bytes;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(gamma.data() + 40 + 24, &nan, 8);
  reseal_payload(gamma);
  EXPECT_THROW(deserialize(gamma), ModelFormatError);
}

// The request motld hands its training process (training_request_codec.hpp): what crosses is
// exactly what train_svm reads, and every damage is refused with a reason.
TEST(TrainingRequestCodecTest, RoundTripsTheSamplesInOrderAndEveryOption) {
  const std::vector<Sample> samples = test::toy_samples(30, 22);
  SvmOptions svm;
  svm.c = 2.5;
  svm.gamma = 0.125;
  svm.eps = 1e-4;
  svm.shrinking = true;
  svm.random_seed = 77;
  svm.grid.enabled = true;
  svm.grid.folds = 3;
  svm.grid.log2_gamma_step = -1.0;
  const std::vector<std::uint8_t> bytes = serialize_training_request(samples, svm, 9);
  const TrainingRequest q = deserialize_training_request(bytes);
  EXPECT_EQ(q.iteration, 9U);
  ASSERT_EQ(q.samples.size(), samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(q.samples[i].label, samples[i].label);
    EXPECT_EQ(q.samples[i].features, samples[i].features);
  }
  EXPECT_EQ(q.svm.c, 2.5);
  EXPECT_EQ(q.svm.gamma, 0.125);
  EXPECT_EQ(q.svm.eps, 1e-4);
  EXPECT_TRUE(q.svm.shrinking);
  EXPECT_EQ(q.svm.random_seed, 77U);
  EXPECT_TRUE(q.svm.grid.enabled);
  EXPECT_EQ(q.svm.grid.folds, 3);
  EXPECT_EQ(q.svm.grid.log2_gamma_step, -1.0);
  EXPECT_EQ(serialize_training_request(q.samples, q.svm, q.iteration), bytes);
}

TEST(TrainingRequestCodecTest, RefusesTruncationFlippedBytesAndBadSamples) {
  const std::vector<Sample> samples = test::toy_samples(4, 23);
  const std::vector<std::uint8_t> bytes = serialize_training_request(samples, SvmOptions{}, 1);
  for (std::size_t size = 0; size < bytes.size(); ++size) {
    const std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(size));
    EXPECT_THROW(deserialize_training_request(cut), TrainingRequestFormatError) << size;
  }
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    std::vector<std::uint8_t> flipped = bytes;
    flipped[i] ^= 0x40;
    EXPECT_THROW(deserialize_training_request(flipped), TrainingRequestFormatError) << i;
  }
  // Valid checksums around invalid content: a label of 0, a NaN feature, a negative C.
  const auto refused = [](std::vector<Sample> s, SvmOptions o, const char* why) {
    std::vector<std::uint8_t> b = serialize_training_request(s, o, 1);
    try {
      deserialize_training_request(b);
      ADD_FAILURE() << "accepted: " << why;
    } catch (const TrainingRequestFormatError& e) {
      EXPECT_NE(std::string(e.what()).find("refused"), std::string::npos) << e.what();
    }
  };
  std::vector<Sample> bad = samples;
  bad[2].label = 0;
  refused(bad, SvmOptions{}, "label 0");
  bad = samples;
  bad[3].features[5] = std::numeric_limits<float>::quiet_NaN();
  refused(bad, SvmOptions{}, "NaN feature");
  SvmOptions negative;
  negative.c = -1.0;
  refused(samples, negative, "negative C");
}

}  // namespace
}  // namespace motl
