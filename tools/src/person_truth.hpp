#pragma once
// What each person was doing in each revolution of a recording, from its truth.jsonl
// (tools/sim/FORMATS.md): posture (walking, standing, sitting) and whether they belong to a
// group. For the evaluation's recall breakdowns; the points themselves come from vlp16_hits.bin.

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "motl/core/time.hpp"
#include "motl/sim/timeline.hpp"

namespace motl::tools {

struct PersonState {
  sim::Activity activity = sim::Activity::kStanding;
  bool in_group = false;  // a member of a group (truth.jsonl "group" present)
};

// Thread-compatible; immutable once read.
class PersonTruth {
 public:
  // Reads DIR/truth.jsonl (revolution lines only). A missing file gives an empty index; a
  // malformed revolution line throws std::runtime_error naming the file and line.
  static PersonTruth read(const std::string& recording_dir);

  // The state of `person` in the truth revolution whose middle (box_stamp_ns) is nearest to
  // `stamp_ns`; false when the index is empty or that revolution does not list the person.
  bool find(TimeNs stamp_ns, std::uint32_t person, PersonState& out) const;
  std::size_t revolutions() const { return revolutions_.size(); }

 private:
  struct Revolution {
    TimeNs box_stamp_ns = 0;
    std::unordered_map<std::uint32_t, PersonState> people;
  };
  std::vector<Revolution> revolutions_;  // in file order (box_stamp_ns ascending)
};

}  // namespace motl::tools
