// The model slot under concurrent readers and a writer. Also built with ThreadSanitizer
// (model_slot_tsan_test): it uses a fake model type so nothing uninstrumented (libsvm) runs.
#include <atomic>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "motl/core/model_slot.hpp"

namespace motl {
namespace {

struct FakeModel {
  explicit FakeModel(int v) : version(v), payload(64, v) {}
  int version;
  std::vector<int> payload;  // every entry equals version: a torn read would show
};

TEST(ModelSlotTest, StartsEmptyAndReturnsWhatWasPublished) {
  BasicModelSlot<FakeModel> slot;
  EXPECT_EQ(slot.snapshot(), nullptr);
  auto model = std::make_shared<const FakeModel>(1);
  slot.publish(model);
  EXPECT_EQ(slot.snapshot(), model);
}

TEST(ModelSlotTest, ReadersSeeWholeModelsInPublicationOrderWhileAWriterPublishes) {
  BasicModelSlot<FakeModel> slot(std::make_shared<const FakeModel>(0));
  constexpr int kVersions = 2000;
  std::atomic<bool> done{false};
  std::atomic<int> inconsistent{0};
  std::vector<std::thread> readers;
  for (int r = 0; r < 3; ++r) {
    readers.emplace_back([&] {
      int last = -1;
      while (!done.load(std::memory_order_acquire)) {
        const std::shared_ptr<const FakeModel> m = slot.snapshot();
        for (int v : m->payload) inconsistent += v != m->version ? 1 : 0;
        inconsistent += m->version < last ? 1 : 0;
        last = m->version;
      }
    });
  }
  for (int v = 1; v <= kVersions; ++v) slot.publish(std::make_shared<const FakeModel>(v));
  done.store(true, std::memory_order_release);
  for (std::thread& t : readers) t.join();
  EXPECT_EQ(inconsistent.load(), 0);
  EXPECT_EQ(slot.snapshot()->version, kVersions);
}

TEST(ModelSlotTest, ASnapshotOutlivesLaterPublications) {
  BasicModelSlot<FakeModel> slot(std::make_shared<const FakeModel>(1));
  const std::shared_ptr<const FakeModel> held = slot.snapshot();
  slot.publish(std::make_shared<const FakeModel>(2));
  slot.publish(nullptr);
  EXPECT_EQ(held->version, 1);
  EXPECT_EQ(held->payload.back(), 1);
  EXPECT_EQ(slot.snapshot(), nullptr);
}

}  // namespace
}  // namespace motl
