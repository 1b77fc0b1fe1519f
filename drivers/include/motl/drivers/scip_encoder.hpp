#pragma once
// Pure SCIP 2.0 encoder: the sensor side of scip_codec.hpp (Hokuyo C-42-03320B, communication
// format and command replies). Every byte the simulated UTM-30LX sends is built here, so the
// simulator and the decoder share one definition of the wire format.
//
// Each function appends one complete reply (or one line) to `out`:
//   echo LF, 2-char status + sum LF, [timestamp + sum LF], [data or KEY:value;sum LF]..., LF
// An echo is the command line as the client sent it, without its line end; the sensor always
// answers with LF line ends.
//
// Free functions, pure and thread-safe. A function that refuses its input (a value that does not
// fit its characters) returns false and appends nothing.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "motl/drivers/scip_codec.hpp"

namespace motl::scip {

// Statuses a sensor sends (spec: status of each command).
inline constexpr std::string_view kStatusOk = "00";
inline constexpr std::string_view kStatusScanData = "99";      // MD/MS/ME: a scan follows
inline constexpr std::string_view kStatusUndefined = "0E";     // command not defined (in this mode)
inline constexpr std::string_view kStatusLaserMalfunction = "01";  // BM
inline constexpr std::string_view kStatusLaserAlreadyOn = "02";    // BM
inline constexpr std::string_view kStatusLaserOff = "10";          // GD/GS/GE with the laser off
inline constexpr std::string_view kStatusHardwareTrouble = "50";   // MD/MS/ME, 50–97

// --- Lines ----------------------------------------------------------------------------------

// payload + sum + LF: a status, timestamp or data line.
void append_line(std::string_view payload, std::string& out);
// "KEY:value;" + sum + LF, the sum over "KEY:value" without the ';' as real sensors send it.
void append_info_line(std::string_view key, std::string_view value, std::string& out);

// --- Replies --------------------------------------------------------------------------------

// echo LF status sum LF LF: QT, BM, RS, TM0/TM2, SCIP2.0, the MD/MS/ME acknowledgement
// ("MD0000108001000\n00P\n\n") and every command answered with an error status.
// `status` must be 2 characters.
void append_status_reply(std::string_view echo, std::string_view status, std::string& out);

// TM1: echo LF "00P" LF, the 24-bit time (taken modulo 2^24) + sum LF, LF.
void append_time_reply(std::string_view echo, std::uint32_t timestamp_ms, std::string& out);

// VV, PP, II: echo LF "00P" LF, one KEY:value line per field in the sensor's order, LF.
void append_version_reply(std::string_view echo, const VersionInfo& version, std::string& out);
void append_parameters_reply(std::string_view echo, const SensorParameters& parameters, std::string& out);
void append_state_reply(std::string_view echo, const SensorState& state, std::string& out);

// The body of a scan: the timestamp line (modulo 2^24), the values as value_chars(type)
// characters each (ME: distance then intensity), cut into blocks of kDataBlockChars characters
// (a value may straddle two blocks), each block + sum LF, then the empty line.
// False when a distance or intensity does not fit its characters (MS: 4095 mm) or ME's
// intensities are not one per distance; a non-ME type ignores `intensity`.
bool append_scan_body(ScanType type, std::uint32_t timestamp_ms, const std::vector<std::uint32_t>& distance_mm,
                      const std::vector<std::uint32_t>& intensity, std::string& out);

// One scan of MD/MS/ME: the echo built from `request` (request.scan_count is the *remaining*
// count the sensor writes; 0 when scanning until QT) followed by ';' + `tag` when tag is not
// empty, "99b", the body. False when the request does not fit its digits, the number of
// distances is not expected_values(request), or the body refuses its values.
bool append_scan_reply(const ScanRequest& request, std::string_view tag, std::uint32_t timestamp_ms,
                       const std::vector<std::uint32_t>& distance_mm, const std::vector<std::uint32_t>& intensity,
                       std::string& out);

// GD/GS/GE single scan: echo ("GDssssbbbbcc"...), "00P", the body.
bool append_single_scan_reply(std::string_view echo, ScanType type, std::uint32_t timestamp_ms,
                              const std::vector<std::uint32_t>& distance_mm,
                              const std::vector<std::uint32_t>& intensity, std::string& out);

// --- What a real UTM-30LX reports -----------------------------------------------------------

namespace utm30lx {
// VV of a UTM-30LX (Hokuyo Automatic, firmware 1.16.01 of 16 Nov 2009, serial H0902680).
VersionInfo version_info();
// PP: MODL UTM-30LX, DMIN 23, DMAX 60000, ARES 1440, AMIN 0, AMAX 1080, AFRT 540, SCAN 2400.
SensorParameters parameters();
// II in the sensor's words for the laser state and the sensor time; STAT begins with "Stable"
// (what urg_c's urg_is_stable looks for) unless `malfunction`.
SensorState state(bool laser_on, std::uint32_t timestamp_ms, bool malfunction);
}  // namespace utm30lx

}  // namespace motl::scip
