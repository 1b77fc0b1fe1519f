// VLP-16 position packet (manual §9.3.3) and the NMEA $GPRMC sentence inside it.

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "byte_io.hpp"
#include "motl/drivers/vlp16_packet.hpp"

namespace motl::vlp16 {

namespace {

constexpr std::size_t kNmeaMaxBytes = kPositionPacketBytes - kNmeaOffset;

std::uint8_t nmea_checksum(const char* begin, const char* end) {
  std::uint8_t sum = 0;
  for (const char* c = begin; c != end; ++c) sum = static_cast<std::uint8_t>(sum ^ static_cast<std::uint8_t>(*c));
  return sum;
}

std::vector<std::string> split_fields(const std::string& body) {
  std::vector<std::string> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = body.find(',', start);
    fields.push_back(body.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

bool all_digits(const std::string& s, std::size_t begin, std::size_t count) {
  if (s.size() < begin + count) return false;
  for (std::size_t i = begin; i < begin + count; ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
  }
  return true;
}

// "ddmm.mmmm" / "dddmm.mmmm" -> degrees; false when malformed.
bool parse_angle(const std::string& value, std::size_t degree_digits, const std::string& hemisphere,
                 char positive, char negative, double& out) {
  if (value.empty() && hemisphere.empty()) {
    out = 0.0;
    return true;
  }
  if (!all_digits(value, 0, degree_digits + 2)) return false;
  char* end = nullptr;
  const double minutes = std::strtod(value.c_str() + degree_digits, &end);
  if (end == nullptr || *end != '\0' || minutes >= 60.0) return false;
  const double degrees = std::atoi(value.substr(0, degree_digits).c_str()) + minutes / 60.0;
  if (hemisphere.size() != 1 || (hemisphere[0] != positive && hemisphere[0] != negative)) return false;
  out = hemisphere[0] == positive ? degrees : -degrees;
  return true;
}

// Days since 1970-01-01 -> civil date (proleptic Gregorian; H. Hinnant's algorithm).
void civil_from_days(std::int64_t days, int& year, int& month, int& day) {
  days += 719468;
  const std::int64_t era = (days >= 0 ? days : days - 146096) / 146097;
  const std::int64_t doe = days - era * 146097;
  const std::int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const std::int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const std::int64_t mp = (5 * doy + 2) / 153;
  day = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  month = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  year = static_cast<int>(yoe + era * 400 + (month <= 2 ? 1 : 0));
}

}  // namespace

std::optional<Gprmc> parse_gprmc(const std::string& sentence) {
  // "$xxRMC,hhmmss[.ss],A,ddmm.mm,N,dddmm.mm,E,speed,course,ddmmyy,magvar,E[,mode]*hh"
  if (sentence.size() < 10 || sentence[0] != '$' || sentence.compare(3, 4, "RMC,") != 0) return std::nullopt;
  const std::size_t star = sentence.rfind('*');
  if (star == std::string::npos || star + 3 != sentence.size()) return std::nullopt;
  const unsigned long declared = std::strtoul(sentence.substr(star + 1).c_str(), nullptr, 16);
  if (!std::isxdigit(static_cast<unsigned char>(sentence[star + 1])) ||
      !std::isxdigit(static_cast<unsigned char>(sentence[star + 2])) ||
      declared != nmea_checksum(sentence.data() + 1, sentence.data() + star)) {
    return std::nullopt;
  }
  const std::vector<std::string> f = split_fields(sentence.substr(1, star - 1));
  if (f.size() < 10) return std::nullopt;
  Gprmc rmc;
  const std::string& time = f[1];
  if (!all_digits(time, 0, 6)) return std::nullopt;
  rmc.hour = std::atoi(time.substr(0, 2).c_str());
  rmc.minute = std::atoi(time.substr(2, 2).c_str());
  rmc.second = std::strtod(time.c_str() + 4, nullptr);
  if (rmc.hour > 23 || rmc.minute > 59 || rmc.second >= 61.0) return std::nullopt;
  if (f[2] != "A" && f[2] != "V") return std::nullopt;
  rmc.valid = f[2] == "A";
  if (!parse_angle(f[3], 2, f[4], 'N', 'S', rmc.latitude_deg)) return std::nullopt;
  if (!parse_angle(f[5], 3, f[6], 'E', 'W', rmc.longitude_deg)) return std::nullopt;
  const std::string& date = f[9];
  if (date.size() != 6 || !all_digits(date, 0, 6)) return std::nullopt;
  rmc.day = std::atoi(date.substr(0, 2).c_str());
  rmc.month = std::atoi(date.substr(2, 2).c_str());
  rmc.year = 2000 + std::atoi(date.substr(4, 2).c_str());
  if (rmc.day < 1 || rmc.day > 31 || rmc.month < 1 || rmc.month > 12) return std::nullopt;
  return rmc;
}

std::string make_gprmc(TimeNs utc_ns, double latitude_deg, double longitude_deg) {
  const std::int64_t seconds = utc_ns / kNsPerS;
  const std::int64_t days = seconds / 86400;
  const std::int64_t second_of_day = seconds % 86400;
  int year = 0, month = 0, day = 0;
  civil_from_days(days, year, month, day);
  const double lat = std::fabs(latitude_deg);
  const double lon = std::fabs(longitude_deg);
  const int lat_deg = static_cast<int>(lat);
  const int lon_deg = static_cast<int>(lon);
  char body[128];
  std::snprintf(body, sizeof body, "GPRMC,%02d%02d%02d,A,%02d%07.4f,%c,%03d%07.4f,%c,000.0,000.0,%02d%02d%02d,,,A",
                static_cast<int>(second_of_day / 3600), static_cast<int>(second_of_day / 60 % 60),
                static_cast<int>(second_of_day % 60), lat_deg, (lat - lat_deg) * 60.0,
                latitude_deg >= 0 ? 'N' : 'S', lon_deg, (lon - lon_deg) * 60.0,
                longitude_deg >= 0 ? 'E' : 'W', day, month, year % 100);
  char sentence[160];
  std::snprintf(sentence, sizeof sentence, "$%s*%02X", body, nmea_checksum(body, body + std::strlen(body)));
  return sentence;
}

DecodeError decode_position_packet(const std::uint8_t* bytes, std::size_t size, PositionPacket& out) {
  if (size != kPositionPacketBytes) return DecodeError::kWrongSize;
  out.timestamp_us = detail::read_le32(bytes + kPositionTimestampOffset);
  if (out.timestamp_us >= kMicrosPerHour) return DecodeError::kBadTimestamp;
  out.pps_status = bytes[kPpsStatusOffset];
  if (out.pps_status > 3) return DecodeError::kBadPosition;
  out.nmea.clear();
  const char* nmea = reinterpret_cast<const char*>(bytes + kNmeaOffset);
  for (std::size_t i = 0; i < kNmeaMaxBytes; ++i) {
    const char c = nmea[i];
    if (c == '\0' || c == '\r' || c == '\n') break;
    if (c < 0x20 || c > 0x7E) return DecodeError::kBadPosition;
    out.nmea.push_back(c);
  }
  out.gprmc = out.nmea.empty() ? std::nullopt : parse_gprmc(out.nmea);
  return DecodeError::kNone;
}

void encode_position_packet(const PositionPacket& packet, std::uint8_t* out) {
  std::memset(out, 0, kPositionPacketBytes);
  detail::write_le32(out + kPositionTimestampOffset, packet.timestamp_us);
  out[kPpsStatusOffset] = packet.pps_status;
  std::string nmea = packet.nmea.substr(0, kNmeaMaxBytes - 2) + "\r\n";
  std::memcpy(out + kNmeaOffset, nmea.data(), nmea.size());
}

}  // namespace motl::vlp16
