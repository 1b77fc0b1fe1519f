// The live view in a real browser (Debian's chromium, headless, driven over the DevTools
// protocol by tests/integration/browser_view.py): motld fed by `motl sim --live` serves its page,
// the page draws frames and tracks, and the stream is cut when the browser goes; `motl view`
// serves an offline run's page with the ground truth, and its slider moves through the frames.
// Each test saves a screenshot in the build tree (test-artifacts/), the one the README shows.

#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>

#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "process_util.hpp"

namespace {

using namespace motl::test;
using nlohmann::json;

const std::string kSource = MOTL_SOURCE_DIR;

// The page's figures, as browser_view.py prints them; discarded JSON when it printed none.
json run_browser(const std::string& url, const fs::path& dir, const std::string& name,
                 const std::vector<std::string>& extra, int* exit_code) {
  std::vector<std::string> args = {"/usr/bin/python3", kSource + "/tests/integration/browser_view.py", url,
                                   (dir / (name + ".png")).string()};
  args.insert(args.end(), extra.begin(), extra.end());
  *exit_code = run_logged(args, dir, name, std::chrono::seconds(240));
  const std::string out = read_text(dir / (name + ".out"));
  const json state = json::parse(out, nullptr, false);
  if (fs::exists(dir / (name + ".png"))) {
    fs::create_directories(fs::path(MOTL_ARTIFACT_DIR));
    fs::copy_file(dir / (name + ".png"), fs::path(MOTL_ARTIFACT_DIR) / (name + ".png"),
                  fs::copy_options::overwrite_existing);
  }
  return state;
}

// Writes the JSON of every whole event in `bytes` (an SSE stream) as one line; returns how many.
int write_events(const std::string& bytes, std::ofstream& lines) {
  int events = 0;
  for (std::size_t at = bytes.find("\ndata: "); at != std::string::npos; at = bytes.find("\ndata: ", at + 1)) {
    const std::size_t end = bytes.find('\n', at + 7);
    if (end == std::string::npos) break;  // cut mid-event at the end
    lines << bytes.substr(at + 7, end - at - 7) << '\n';
    ++events;
  }
  return events;
}

// Reads GET /live until `wanted` whole events have arrived or `deadline` has passed (a loaded
// machine, or a sanitized build, delivers fewer than the 10 a second of a quiet one), writes
// each event's JSON as one line of `out`, and returns how many there were.
int record_stream(std::uint16_t port, const fs::path& out, int wanted, std::chrono::seconds deadline) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return -1;
  timeval timeout{1, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  const std::string request = "GET /live HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string bytes;
  char buffer[65536];
  // Blank lines so far: the stream's `retry:` line ends with one, then every event.
  int blank = 0;
  for (const auto until = Clock::now() + deadline; Clock::now() < until && blank <= wanted;) {
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n == 0) break;
    if (n <= 0) continue;
    const std::size_t from = bytes.empty() ? 0 : bytes.size() - 1;  // a blank line across two reads
    bytes.append(buffer, static_cast<std::size_t>(n));
    for (std::size_t at = bytes.find("\n\n", from); at != std::string::npos; at = bytes.find("\n\n", at + 2)) ++blank;
  }
  ::close(fd);
  std::ofstream lines(out);
  return write_events(bytes, lines);
}

// Every line of `file` valid under config/schema/motld-view.schema.json (Debian's jsonschema).
void expect_valid_frames(const fs::path& file, const fs::path& dir, int lines) {
  EXPECT_EQ(run_logged({"/usr/bin/python3", kSource + "/tests/integration/validate_json_lines.py",
                        kSource + "/config/schema/motld-view.schema.json", file.string()},
                       dir, "schema", std::chrono::seconds(120)),
            0)
      << read_text(dir / "schema.out") << read_text(dir / "schema.err");
  EXPECT_EQ(read_text(dir / "schema.out"), std::to_string(lines) + " valid\n");
}

TEST(LiveViewBrowserTest, MotldFedBySimLiveShowsTracksInTheBrowserAndCutsTheStreamWhenItGoes) {
  const fs::path dir = make_temp_dir("motl-live-view");
  ASSERT_FALSE(dir.empty());
  const fs::path ready = dir / "motld.ready";
  const pid_t motld = spawn(motld_command(MOTLD_PATH, dir, ready, {"detection.sensor_x_m=0.1", "detection.sensor_z_m=0.85"}),
                            dir / "motld.out", dir / "motld.err");
  ASSERT_GT(motld, 0);
  ASSERT_TRUE(poll_until([&] { return fs::exists(ready); }, std::chrono::seconds(30))) << read_text(dir / "motld.err");
  const auto info = read_key_values(ready);
  const std::string port = info.at("vlp16_port"), status_port = info.at("status_port");
  const pid_t sim = spawn({MOTL_TOOL_PATH, "sim", "--scene", kSource + "/config/scenes/atrium.yaml", "--seed", "5",
                           "--duration", "120", "--live", "127.0.0.1:" + port, "--position-port",
                           info.at("vlp16_position_port"), "--odom-port", info.at("odometry_port")},
                          dir / "sim.out", dir / "sim.err");
  ASSERT_GT(sim, 0);
  const std::uint16_t status = static_cast<std::uint16_t>(std::stoi(status_port));
  // The page is motld's, whole.
  EXPECT_NE(http_get(status, "/").find("<title>MOTL live view</title>"), std::string::npos);
  EXPECT_EQ(http_get(status, "/view/info"), "{\"offline\":false}");

  int code = -1;
  const json page = run_browser("http://127.0.0.1:" + status_port + "/", dir, "live-view",
                                {"--frames", "40", "--tracks", "2", "--timeout", "150"}, &code);
  EXPECT_EQ(code, 0) << read_text(dir / "live-view.out") << read_text(dir / "live-view.err");
  ASSERT_TRUE(page.is_object()) << read_text(dir / "live-view.out") << read_text(dir / "live-view.err");
  EXPECT_GE(page["frames"].get<int>(), 40);
  EXPECT_GE(page["tracks_seen"].get<int>(), 2);
  EXPECT_EQ(page["connection"], "live");
  EXPECT_GT(page["points"].get<int>(), 1000);   // the VLP-16's points, decimated
  EXPECT_GE(page["learning_rows"].get<int>(), 5);  // the panel read /status
  EXPECT_TRUE(page["truth"].is_null());         // live: no ground truth
  // The browser is gone: its stream was cut, and the pipeline stopped building frames for it.
  std::string s;
  EXPECT_TRUE(poll_until([&] {
    s = http_get(status, "/status");
    return json_number(s, "viewers") == 0;
  }, std::chrono::seconds(20))) << s;
  EXPECT_GE(json_number(s, "viewers_total"), 1);
  EXPECT_GE(json_number(s, "view_frames_sent"), 40);
  // The stream's frames follow the documented schema.
  const int events = record_stream(status, dir / "live.jsonl", 30, std::chrono::seconds(60));
  EXPECT_GE(events, 30);
  expect_valid_frames(dir / "live.jsonl", dir, events);

  ::kill(sim, SIGTERM);
  wait_for(sim, std::chrono::seconds(20));
  ::kill(motld, SIGTERM);
  const int motld_status = wait_for(motld, std::chrono::seconds(30));
  EXPECT_TRUE(motld_status != -1 && WIFEXITED(motld_status) && WEXITSTATUS(motld_status) == 0)
      << read_text(dir / "motld.err");
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

TEST(LiveViewBrowserTest, MotlViewServesAnOfflineRunWithTheGroundTruthAndScrubs) {
  const fs::path dir = make_temp_dir("motl-view");
  ASSERT_FALSE(dir.empty());
  ASSERT_EQ(run_logged({MOTL_TOOL_PATH, "sim", "--scene", kSource + "/config/scenes/atrium.yaml", "--seed", "6",
                        "--duration", "20", "--out", (dir / "rec").string(), "--quiet"},
                       dir, "sim"),
            0)
      << read_text(dir / "sim.err");
  // Bad command lines exit 2 with the reason, as every motl command.
  EXPECT_EQ(run_logged({MOTL_TOOL_PATH, "view"}, dir, "no-args"), 2);
  EXPECT_NE(read_text(dir / "no-args.err").find("--recording or --bag is required"), std::string::npos)
      << read_text(dir / "no-args.err");
  EXPECT_EQ(run_logged({MOTL_TOOL_PATH, "view", "--recording", (dir / "missing").string()}, dir, "missing"), 2);
  EXPECT_EQ(run_logged({MOTL_TOOL_PATH, "view", "--recording", (dir / "rec").string(), "--points", "5"}, dir, "points"), 2);
  EXPECT_EQ(run_logged({MOTL_TOOL_PATH, "view", "--help"}, dir, "help"), 0);
  const fs::path ready = dir / "view.ready";
  const pid_t view = spawn({MOTL_TOOL_PATH, "view", "--recording", (dir / "rec").string(), "--port", "0",
                            "--ready-file", ready.string(), "--quiet"},
                           dir / "view.out", dir / "view.err");
  ASSERT_GT(view, 0);
  ASSERT_TRUE(poll_until([&] { return fs::exists(ready); }, std::chrono::seconds(120))) << read_text(dir / "view.err");
  const std::string port = read_key_values(ready).at("port");
  const std::uint16_t p = static_cast<std::uint16_t>(std::stoi(port));
  const json info = json::parse(http_get(p, "/view/info"), nullptr, false);
  ASSERT_TRUE(info.is_object());
  EXPECT_TRUE(info["offline"].get<bool>());
  EXPECT_TRUE(info["truth"].get<bool>());
  const int frames = info["frames"].get<int>();
  EXPECT_GE(frames, 190);  // one per revolution of 20 s at 10 Hz
  EXPECT_EQ(json::parse(http_get(p, "/view/frame?i=0"))["seq"], 1);
  EXPECT_EQ(http_get(p, "/view/frame?i=" + std::to_string(frames)), "{\"error\":\"Not Found\"}\n");
  EXPECT_EQ(http_get(p, "/view/frame?i=x"), "{\"error\":\"Not Found\"}\n");
  {
    std::ofstream lines(dir / "frames.jsonl");
    for (int i = 0; i < frames; i += 20) lines << http_get(p, "/view/frame?i=" + std::to_string(i)) << '\n';
  }
  expect_valid_frames(dir / "frames.jsonl", dir, (frames + 19) / 20);
  EXPECT_TRUE(json::parse(http_get(p, "/view/frame?i=" + std::to_string(frames - 1))).contains("truth"));

  int code = -1;
  const json page = run_browser("http://127.0.0.1:" + port + "/", dir, "motl-view",
                                {"--frames", "8", "--tracks", "2", "--timeout", "60", "--scrub"}, &code);
  EXPECT_EQ(code, 0) << read_text(dir / "motl-view.out") << read_text(dir / "motl-view.err");
  ASSERT_TRUE(page.is_object()) << read_text(dir / "motl-view.err");
  EXPECT_TRUE(page["offline"].get<bool>());
  EXPECT_EQ(page["count"].get<int>(), frames);
  EXPECT_GT(page["index"].get<int>(), 0);  // the slider moved the page on
  EXPECT_EQ(page["seq"].get<int>(), page["index"].get<int>() + 1);
  EXPECT_GE(page["truth"].get<int>(), 1);  // people of the truth drawn beside the detections

  ::kill(view, SIGTERM);
  const int status = wait_for(view, std::chrono::seconds(20));
  EXPECT_TRUE(status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_text(dir / "view.err");
  EXPECT_FALSE(fs::exists(ready));

  // A run longer than --max-frames keeps every 2nd, 4th, ... revolution, never more frames.
  const fs::path capped_ready = dir / "capped.ready";
  const pid_t capped = spawn({MOTL_TOOL_PATH, "view", "--recording", (dir / "rec").string(), "--port", "0",
                              "--max-frames", "50", "--ready-file", capped_ready.string(), "--quiet"},
                             dir / "capped.out", dir / "capped.err");
  ASSERT_TRUE(poll_until([&] { return fs::exists(capped_ready); }, std::chrono::seconds(120)))
      << read_text(dir / "capped.err");
  const std::uint16_t capped_port = static_cast<std::uint16_t>(std::stoi(read_key_values(capped_ready).at("port")));
  const json capped_info = json::parse(http_get(capped_port, "/view/info"), nullptr, false);
  ASSERT_TRUE(capped_info.is_object());
  EXPECT_LE(capped_info["frames"].get<int>(), 50);
  EXPECT_GE(capped_info["frames"].get<int>(), 25);
  // Frames stay in revolution order, evenly spaced.
  const int second = json::parse(http_get(capped_port, "/view/frame?i=1"))["seq"].get<int>();
  EXPECT_GT(second, 1);
  EXPECT_EQ(json::parse(http_get(capped_port, "/view/frame?i=2"))["seq"].get<int>(), 2 * second - 1);
  ::kill(capped, SIGTERM);
  const int capped_status = wait_for(capped, std::chrono::seconds(20));
  EXPECT_TRUE(capped_status != -1 && WIFEXITED(capped_status) && WEXITSTATUS(capped_status) == 0);
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

}  // namespace
