// `motl vlp16-dump` as users run it: CSV header, one line per decoded point, summary, refusals.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <sstream>
#include <string>

namespace {

const std::string kMotl = MOTL_TOOL;
const std::string kData = MOTL_TEST_DATA_DIR;

struct ToolRun {
  int status = -1;
  std::string out;
};

ToolRun run(const std::string& args) {
  ToolRun r;
  FILE* pipe = popen((kMotl + " " + args + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 65536> buffer{};
  std::size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(Vlp16DumpTest, PrintsOneCsvLinePerPointOfTheRealCapture) {
  const ToolRun summary = run("vlp16-dump --summary " + kData + "/vlp16_real_84packets.pcap");
  ASSERT_EQ(summary.status, 0) << summary.out;
  EXPECT_NE(summary.out.find("data packets: 84"), std::string::npos) << summary.out;
  EXPECT_NE(summary.out.find("product: VLP-16 (0x22)"), std::string::npos) << summary.out;
  EXPECT_NE(summary.out.find("return mode: strongest"), std::string::npos) << summary.out;
  EXPECT_NE(summary.out.find("errors: 0"), std::string::npos) << summary.out;
  const std::size_t at = summary.out.find("points: ");
  ASSERT_NE(at, std::string::npos);
  const long points = std::stol(summary.out.substr(at + 8));

  const ToolRun csv = run("vlp16-dump " + kData + "/vlp16_real_84packets.pcap");
  ASSERT_EQ(csv.status, 0);
  std::istringstream lines(csv.out);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "revolution,laser,return,azimuth_deg,distance_m,intensity,x,y,z,stamp_ns");
  long rows = 0;
  while (std::getline(lines, line)) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 9) << line;
  }
  EXPECT_EQ(rows, points);
}

TEST(Vlp16DumpTest, RefusesTheHdl32eCaptureNamingTheProduct) {
  const ToolRun r = run("vlp16-dump --summary " + kData + "/hdl32e_real_100packets.pcap");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("HDL-32E"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("unsupported_product: 84"), std::string::npos) << r.out;
}

TEST(Vlp16DumpTest, BadArgumentsAndMissingFilesFailClearly) {
  const ToolRun none = run("vlp16-dump");
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.out.find("file is required"), std::string::npos) << none.out;
  const ToolRun port = run("vlp16-dump --port 70000 " + kData + "/vlp16_real_84packets.pcap");
  EXPECT_EQ(port.status, 2);
  EXPECT_NE(port.out.find("--port"), std::string::npos) << port.out;
  const ToolRun missing = run("vlp16-dump no-such.pcap");
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.out.find("no-such.pcap"), std::string::npos) << missing.out;
  const ToolRun help = run("vlp16-dump --help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.out.find("revolution,laser,return"), std::string::npos);
}

}  // namespace
