// RINEX observation files (2.10/2.11, 3.02-3.05, 4.00 observation records) into time-stamped structs,
// plain, gzip-compressed and Hatanaka-compressed (CRINEX 1.0 / 3.0, see crinex.hpp) alike.
//
// Two ways in:
//   RinexObsReader r(path);            // streaming: the header is read by the constructor,
//   ObsEpoch ep;                       // then one epoch per next(); buffers of `ep` are reused,
//   while (r.next(ep)) { ... }         // so a 24 h file never sits in memory
//   RinexObsData all = read_rinex_obs(path);   // whole file
//
// Errors: a header that cannot be parsed (no RINEX VERSION / TYPE, not an observation file, no
// END OF HEADER, unsupported version) throws gilnav::ParseError naming file and line. Everything after
// the header degrades instead of throwing: a corrupted epoch record, a truncated file, unknown
// observation codes or malformed fields become entries "file:line: text" of warnings(), and the reader
// continues with the next epoch it can resynchronise to:
//   - RINEX 3/4: an epoch record with a bad date is dropped and its announced satellite records are
//     skipped; with a bad flag or count, lines are skipped up to the next '>' record;
//   - RINEX 2: an epoch record is recognised by its fixed layout (blanks and the '.' of the seconds);
//     unrecognisable lines are skipped up to the next valid epoch record;
//   - an epoch cut short (end of file, or the next epoch record where a satellite record was due)
//     keeps the satellites read; an observation field without its decimal point (a cut line) is
//     dropped with a warning; a corrupt or truncated gzip stream ends the data with a warning;
//   - CRINEX: see crinex.hpp (records of an epoch with a bad date are still decoded to keep the
//     difference arcs in step; after an unusable epoch line, decoding resumes at the next full one).
//
// Values are stored as in the file (pseudorange m, phase cycles, Doppler Hz, signal strength in the
// unit of SIGNAL STRENGTH UNIT), divided by SYS / SCALE FACTOR when present. Only non-blank
// observations are stored.
//
// Epoch times are converted to GPST: file time system GPS, GAL, QZS, IRN: same scale; BDT: GPST = BDT +
// 14 s; GLO and UTC: the RINEX specification defines GLO in observation files as UTC (not Moscow time,
// no +3 h), so both go through the leap-second table (gpst_from_utc).
//
// RINEX 2 observation types are mapped to RINEX 3 codes per system (rinex2_to_rinex3_code):
//   GPS/QZSS: C1->C1C P1->C1W L1->L1C D1->D1C S1->S1C; C2->C2X P2->C2W L2->L2W D2->D2W S2->S2W;
//             C5/L5/D5/S5 -> ?5X
//   GLONASS:  C1->C1C P1->C1P L1->L1C D1->D1C S1->S1C; C2->C2C P2->C2P L2->L2P D2->D2P S2->S2P
//   Galileo:  band 1,5,6,7,8 -> ?nX (e.g. C1->C1X, L5->L5X, C7->C7X)
//   SBAS:     band 1 -> ?1C, band 5 -> ?5X;   BeiDou (RINEX 2.12 style): band 1/2 -> ?2I, 7 -> ?7I, 6 -> ?6I
//   GLONASS band 3 -> ?3X;  IRNSS band 5/9 -> ?5A/?9A.  A blank satellite letter in RINEX 2 means GPS.
// Unknown RINEX 2 types are kept as "<type><band> " with a warning.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gilnav/core/satellite.hpp"
#include "gilnav/core/time.hpp"

namespace gilnav {

// A RINEX 3 observation code (type, band, attribute), e.g. "C1C", "L2W", stored in 3 bytes.
struct ObsCode {
  char type = ' ';  // C L D S X
  char band = ' ';  // 1..9
  char attr = ' ';  // tracking mode / channel (C, W, Q, X, ...)

  constexpr ObsCode() = default;
  constexpr ObsCode(char t, char b, char a) : type(t), band(b), attr(a) {}
  // From the first up to 3 characters of text ("L1C"; "L1" gives attribute ' ').
  constexpr ObsCode(const char* text)  // NOLINT(google-explicit-constructor): ObsCode("L1C") and "L1C"
      : type(text[0] ? text[0] : ' '),
        band(text[0] && text[1] ? text[1] : ' '),
        attr(text[0] && text[1] && text[2] ? text[2] : ' ') {}
  constexpr uint32_t key() const {
    return (static_cast<uint32_t>(static_cast<unsigned char>(type)) << 16) |
           (static_cast<uint32_t>(static_cast<unsigned char>(band)) << 8) | static_cast<unsigned char>(attr);
  }
  std::string str() const;  // "C1C" (trailing blanks removed)
  // True for the codes RINEX 3.05/4.00 define (type C L D S with band 1-9 and a known attribute, or X1).
  bool is_known() const;
  constexpr bool operator==(const ObsCode& o) const { return key() == o.key(); }
  constexpr bool operator!=(const ObsCode& o) const { return key() != o.key(); }
  constexpr bool operator<(const ObsCode& o) const { return key() < o.key(); }
};

// One observation: code, value, loss-of-lock indicator (0-7, blank = 0), signal strength (1-9, blank = 0).
struct ObsSignal {
  ObsCode code;
  uint8_t lli = 0;
  uint8_t ssi = 0;
  double value = 0.0;
};

// The observations of one satellite: signals [first, first + count) of ObsEpoch::signals.
struct SatObs {
  SatId sat;
  uint32_t first = 0;
  uint16_t count = 0;
};

struct ObsEpoch {
  GpsTime time;                  // GPST (event records with a blank date: time of the previous epoch)
  int flag = 0;                  // 0 ok, 1 power failure, 2-5 events, 6 cycle-slip records
  bool has_rx_clock = false;     // receiver clock offset given in the epoch record
  double rx_clock_offset_s = 0;  // [s]
  int line = 0;                  // 1-based line of the epoch record in the file
  std::vector<SatObs> sats;      // sorted by SatId (for flags 0, 1, 6)
  std::vector<ObsSignal> signals;
  std::vector<std::string> special_records;  // the lines following an event record (flags 2-5)

  void clear();  // keeps the capacity of the buffers
  const SatObs* find(const SatId& sat) const;  // binary search; nullptr when absent
  const ObsSignal* find(const SatId& sat, ObsCode code) const;
  std::optional<double> value(const SatId& sat, ObsCode code) const;
  const ObsSignal* begin(const SatObs& s) const { return signals.data() + s.first; }
  const ObsSignal* end(const SatObs& s) const { return signals.data() + s.first + s.count; }
};

enum class RinexTimeSystem : uint8_t { GPS, GLO, GAL, BDT, QZS, IRN, UTC };
const char* time_system_name(RinexTimeSystem ts);

struct PhaseShift {
  GnssSystem system = GnssSystem::Unknown;
  ObsCode code;
  double shift_cycles = 0.0;
  std::vector<SatId> sats;  // empty: all satellites of the system
};

// SYS / DCBS APPLIED, SYS / PCVS APPLIED.
struct AppliedCorrection {
  GnssSystem system = GnssSystem::Unknown;
  std::string program;
  std::string source;
};

struct RinexObsHeader {
  double version = 0.0;    // e.g. 2.11, 3.05
  int crinex_version = 0;  // 0 plain RINEX, 1 CRINEX 1.0, 3 CRINEX 3.0
  char file_type = 'O';
  char system_char = 'M';  // G R E C J S I M (blank in RINEX 2 = G)
  std::string program, run_by, date;
  std::string marker_name, marker_number, marker_type, observer, agency;
  std::string receiver_number, receiver_type, receiver_version;
  std::string antenna_number, antenna_type;
  Eigen::Vector3d approx_position_ecef_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d antenna_delta_hen_m = Eigen::Vector3d::Zero();  // height, east, north
  // Observation codes per system (index = GnssSystem), in record order. For RINEX 2 the single type
  // list is mapped to RINEX 3 codes for every system (see rinex2_to_rinex3_code).
  std::array<std::vector<ObsCode>, kNumGnssSystems> obs_types;
  std::vector<std::string> rinex2_types;  // RINEX 2 "# / TYPES OF OBSERV" as in the file ("L1", "P2")
  std::array<std::vector<double>, kNumGnssSystems> scale_factors;  // per obs_types entry, 1 when absent
  std::string signal_strength_unit;
  RinexTimeSystem time_system = RinexTimeSystem::GPS;
  bool has_time_of_first_obs = false;
  CalendarTime time_of_first_obs;  // as written, in time_system
  GpsTime first_obs_gpst;
  bool has_time_of_last_obs = false;
  GpsTime last_obs_gpst;
  double interval_s = 0.0;  // 0 when absent
  std::array<int, 100> glonass_frequency_channel{};  // k by slot (1..99); valid where has_glonass_fcn
  std::array<bool, 100> has_glonass_fcn{};
  std::vector<PhaseShift> phase_shifts;
  std::vector<std::pair<ObsCode, double>> glonass_code_phase_bias_m;  // GLONASS COD/PHS/BIS
  std::vector<AppliedCorrection> dcbs_applied, pcvs_applied;
  bool has_leap_seconds = false;
  int leap_seconds = 0;  // current number of leap seconds (GPS-UTC in a GPS file)
  int num_satellites = 0;
  std::vector<std::string> comments;
  int header_lines = 0;  // number of lines up to and including END OF HEADER

  const std::vector<ObsCode>& types(GnssSystem s) const { return obs_types[static_cast<int>(s)]; }
  std::optional<int> glonass_fcn(int slot) const;
};

// RINEX 2 observation type ("L1", "P2", "C5") of a system -> RINEX 3 code (mapping in the file comment).
ObsCode rinex2_to_rinex3_code(GnssSystem system, const std::string& rinex2_type);

// Streaming reader.
class RinexObsReader {
 public:
  // Opens the file (plain, gzip, CRINEX) and parses the header. Throws Error when the file cannot be
  // opened and ParseError when the header cannot be parsed.
  explicit RinexObsReader(const std::string& path);
  ~RinexObsReader();
  RinexObsReader(const RinexObsReader&) = delete;
  RinexObsReader& operator=(const RinexObsReader&) = delete;

  const RinexObsHeader& header() const;
  // Next epoch record (data epochs, flags 0/1/6, and event records, flags 2-5); false at the end of
  // the file (or at a truncation, which is then reported in warnings()). Never throws for bad data.
  bool next(ObsEpoch& epoch);
  const std::vector<std::string>& warnings() const;
  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct RinexObsData {
  RinexObsHeader header;  // as in the header section; updates by event records (flags 3, 4) are applied
                          // to RinexObsReader::header() while streaming
  std::vector<ObsEpoch> epochs;
  std::vector<std::string> warnings;
};

// Whole file. keep_events: also keep the event records (flags 2-5) in epochs.
RinexObsData read_rinex_obs(const std::string& path, bool keep_events = false);

}  // namespace gilnav
