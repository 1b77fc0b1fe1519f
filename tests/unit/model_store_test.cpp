#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "learning_test_data.hpp"
#include "motl/core/learner_state_codec.hpp"
#include "motl/core/model_codec.hpp"
#include "motl/core/svm_training.hpp"
#include "motl/daemon/model_store.hpp"

namespace motl::daemon {
namespace {
namespace fs = std::filesystem;

class ModelStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("motl_model_store_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  static const Model& model(std::uint32_t iteration) {
    static const Model a = train_svm(test::toy_samples(40, 31), SvmOptions{}, 1);
    static const Model b = train_svm(test::toy_samples(40, 32), SvmOptions{}, 2);
    return iteration == 1 ? a : b;
  }
  static void write_bytes(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  }
  fs::path dir_;
};

TEST_F(ModelStoreTest, SavedModelLoadsBackWithIdenticalBytes) {
  save_model(dir_, model(1));
  const LoadedModel loaded = load_latest_model(dir_);
  ASSERT_NE(loaded.model, nullptr);
  EXPECT_TRUE(loaded.refused.empty());
  EXPECT_EQ(loaded.path, dir_ / kModelFileName);
  EXPECT_EQ(serialize(*loaded.model), serialize(model(1)));
  EXPECT_FALSE(fs::exists(dir_ / kPreviousModelFileName));
}

TEST_F(ModelStoreTest, KeepsThePreviousModelAndIterationCopies) {
  save_model(dir_, model(1), true);
  save_model(dir_, model(2), true);
  EXPECT_EQ(load_latest_model(dir_).model->iteration(), 2U);
  EXPECT_EQ(deserialize(read_whole_file(dir_ / kPreviousModelFileName)).iteration(), 1U);
  EXPECT_TRUE(fs::exists(dir_ / "model-1.bin"));
  EXPECT_TRUE(fs::exists(dir_ / "model-2.bin"));
}

TEST_F(ModelStoreTest, FallsBackToThePreviousModelWhenTheNewestIsTruncatedOrFlipped) {
  save_model(dir_, model(1));
  save_model(dir_, model(2));
  const std::vector<std::uint8_t> newest = read_whole_file(dir_ / kModelFileName);
  std::mt19937 rng(33);
  std::vector<std::size_t> offsets;
  for (std::size_t s = 0; s < newest.size(); s += 97) offsets.push_back(s);
  for (std::size_t size : offsets) {
    write_bytes(dir_ / kModelFileName, std::vector<std::uint8_t>(newest.begin(), newest.begin() + static_cast<std::ptrdiff_t>(size)));
    const LoadedModel loaded = load_latest_model(dir_);
    ASSERT_NE(loaded.model, nullptr) << size;
    EXPECT_EQ(loaded.model->iteration(), 1U);
    EXPECT_EQ(loaded.path, dir_ / kPreviousModelFileName);
    ASSERT_EQ(loaded.refused.size(), 1U);
    EXPECT_NE(loaded.refused[0].find("model.bin"), std::string::npos);
  }
  for (int k = 0; k < 50; ++k) {
    std::vector<std::uint8_t> bad = newest;
    bad[std::uniform_int_distribution<std::size_t>(0, bad.size() - 1)(rng)] ^= 0x04;
    write_bytes(dir_ / kModelFileName, bad);
    EXPECT_EQ(load_latest_model(dir_).model->iteration(), 1U);
  }
}

TEST_F(ModelStoreTest, CrashBetweenTheRenamesLeavesThePreviousModelLoadable) {
  save_model(dir_, model(1));
  // The state a crash after "model.bin -> model.prev" and before "tmp -> model.bin" leaves.
  fs::rename(dir_ / kModelFileName, dir_ / kPreviousModelFileName);
  const std::vector<std::uint8_t> partial = serialize(model(2));
  write_bytes(dir_ / "model.bin.tmp.12345", std::vector<std::uint8_t>(partial.begin(), partial.begin() + 100));
  const LoadedModel loaded = load_latest_model(dir_);
  ASSERT_NE(loaded.model, nullptr);
  EXPECT_EQ(loaded.model->iteration(), 1U);
  EXPECT_EQ(remove_stale_temp_files(dir_), 1U);
  EXPECT_FALSE(fs::exists(dir_ / "model.bin.tmp.12345"));
  save_model(dir_, model(2));  // learning resumes
  EXPECT_EQ(load_latest_model(dir_).model->iteration(), 2U);
}

TEST_F(ModelStoreTest, CorruptNewestNeverReplacesAGoodPrevious) {
  save_model(dir_, model(1));
  save_model(dir_, model(2));
  write_bytes(dir_ / kModelFileName, {1, 2, 3});  // bit rot on the newest
  save_model(dir_, model(2));
  EXPECT_EQ(deserialize(read_whole_file(dir_ / kPreviousModelFileName)).iteration(), 1U);
}

TEST_F(ModelStoreTest, NothingLoadableGivesNoModelAndReasons) {
  LoadedModel none = load_latest_model(dir_);
  EXPECT_EQ(none.model, nullptr);
  EXPECT_TRUE(none.refused.empty());
  fs::create_directories(dir_);
  write_bytes(dir_ / kModelFileName, {'x'});
  write_bytes(dir_ / kPreviousModelFileName, {});
  none = load_latest_model(dir_);
  EXPECT_EQ(none.model, nullptr);
  EXPECT_EQ(none.refused.size(), 2U);
}

TEST_F(ModelStoreTest, FailedSaveThrowsAndLeavesTheOldModel) {
  save_model(dir_, model(1));
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores directory permissions";
  fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec);
  EXPECT_THROW(save_model(dir_, model(2)), StoreError);
  fs::permissions(dir_, fs::perms::owner_all);
  EXPECT_EQ(load_latest_model(dir_).model->iteration(), 1U);
}

TEST_F(ModelStoreTest, SampleStoreSurvivesARestartAndCorruptionFallsBack) {
  BatchLearner learner(LearnerOptions{});
  for (const Sample& s : test::toy_samples(20, 34)) learner.add(s);
  save_learner_state(dir_, learner.state());
  for (const Sample& s : test::toy_samples(10, 35)) learner.add(s);
  save_learner_state(dir_, learner.state());
  LoadedLearnerState loaded = load_learner_state(dir_);
  ASSERT_TRUE(loaded.state.has_value());
  EXPECT_EQ(serialize_learner_state(*loaded.state), serialize_learner_state(learner.state()));
  std::vector<std::uint8_t> bytes = read_whole_file(dir_ / kSampleStoreFileName);
  bytes[bytes.size() / 2] ^= 0x01;
  write_bytes(dir_ / kSampleStoreFileName, bytes);
  loaded = load_learner_state(dir_);
  ASSERT_TRUE(loaded.state.has_value());
  EXPECT_EQ(loaded.state->positives_seen + loaded.state->negatives_seen, 20U);  // the previous save
  ASSERT_EQ(loaded.refused.size(), 1U);
  EXPECT_NE(loaded.refused[0].find("checksum"), std::string::npos);
}

}  // namespace
}  // namespace motl::daemon
