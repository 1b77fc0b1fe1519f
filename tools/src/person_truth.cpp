#include "person_truth.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace motl::tools {

namespace {

constexpr const char* kRevolutionPrefix = "{\"revolution\":";

// The number after `"key":` at or after `from`, within [from, end); npos when absent.
std::size_t find_key(const std::string& line, const char* key, std::size_t from, std::size_t end) {
  const std::size_t at = line.find(key, from);
  return at == std::string::npos || at >= end ? std::string::npos : at + std::strlen(key);
}

}  // namespace

// truth.jsonl is written by one writer in a fixed layout (tools/sim/src/truth.cpp): a person entry
// is {"id":N,"class":"person","state":"S"[,"group":G],"world_box":...}, and the people list ends
// at "],\"movers\":". A key scan over that layout is enough and ~50x faster than a JSON parse of
// every line.
PersonTruth PersonTruth::read(const std::string& recording_dir) {
  PersonTruth truth;
  const std::string path = recording_dir + "/truth.jsonl";
  std::ifstream in(path, std::ios::binary);
  if (!in) return truth;
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.compare(0, std::strlen(kRevolutionPrefix), kRevolutionPrefix) != 0) continue;  // Hokuyo scans
    auto fail = [&](const char* what) {
      throw std::runtime_error(path + ":" + std::to_string(line_number) + ": " + what);
    };
    Revolution r;
    const std::size_t stamp = find_key(line, "\"box_stamp_ns\":", 0, line.size());
    const std::size_t people = find_key(line, "\"people\":[", 0, line.size());
    const std::size_t movers = line.find("],\"movers\":", people == std::string::npos ? 0 : people);
    if (stamp == std::string::npos || people == std::string::npos || movers == std::string::npos) {
      fail("not a revolution line (box_stamp_ns, people or movers missing)");
    }
    r.box_stamp_ns = std::strtoll(line.c_str() + stamp, nullptr, 10);
    std::size_t at = people;
    while ((at = find_key(line, "{\"id\":", at, movers)) != std::string::npos) {
      const auto id = static_cast<std::uint32_t>(std::strtoul(line.c_str() + at, nullptr, 10));
      const std::size_t box = line.find("\"world_box\":", at);
      if (box == std::string::npos || box > movers) fail("person entry without world_box");
      PersonState s;
      const std::size_t state = find_key(line, "\"state\":\"", at, box);
      if (state == std::string::npos) fail("person entry without state");
      if (line.compare(state, 8, "walking\"") == 0) {
        s.activity = sim::Activity::kWalking;
      } else if (line.compare(state, 8, "sitting\"") == 0) {
        s.activity = sim::Activity::kSitting;
      } else if (line.compare(state, 9, "standing\"") == 0) {
        s.activity = sim::Activity::kStanding;
      } else {
        fail("unknown person state");
      }
      s.in_group = find_key(line, "\"group\":", at, box) != std::string::npos;
      r.people.emplace(id, s);
      at = box;
    }
    truth.revolutions_.push_back(std::move(r));
  }
  return truth;
}

bool PersonTruth::find(TimeNs stamp_ns, std::uint32_t person, PersonState& out) const {
  if (revolutions_.empty()) return false;
  const auto after = std::lower_bound(revolutions_.begin(), revolutions_.end(), stamp_ns,
                                      [](const Revolution& r, TimeNs t) { return r.box_stamp_ns < t; });
  auto nearest = after;
  if (after == revolutions_.end() ||
      (after != revolutions_.begin() && stamp_ns - std::prev(after)->box_stamp_ns < after->box_stamp_ns - stamp_ns)) {
    nearest = std::prev(after);
  }
  const auto it = nearest->people.find(person);
  if (it == nearest->people.end()) return false;
  out = it->second;
  return true;
}

}  // namespace motl::tools
