#include "gilnav/core/time.hpp"

#include <array>
#include <cmath>
#include <cstdio>

#include "gilnav/core/error.hpp"

namespace gilnav {
namespace {

// Days since 1970-01-01 of a proleptic Gregorian date (civil-from-days algorithm, H. Hinnant's
// published derivation of the Gregorian calendar arithmetic).
constexpr int64_t days_from_civil(int64_t y, int m, int d) {
  y -= m <= 2;
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const int64_t yoe = y - era * 400;
  const int64_t doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

void civil_from_days(int64_t z, int* y, int* m, int* d) {
  z += 719468;
  const int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const int64_t doe = z - era * 146097;
  const int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const int64_t mp = (5 * doy + 2) / 153;
  *d = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  *m = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  *y = static_cast<int>(yoe + era * 400 + (*m <= 2));
}

// constexpr: a constant, not a dynamically initialised global (a GpsTime built from a calendar date
// during another file's static initialisation saw 0 here and was 3657 days late).
constexpr int64_t kGpsEpochDays = days_from_civil(1980, 1, 6);

// Calendar read on a uniform scale -> whole seconds since the GPS epoch + fraction.
GpsTime naive_from_calendar(const CalendarTime& c) {
  const int64_t days = days_from_civil(c.year, c.month, c.day) - kGpsEpochDays;
  const double whole = std::floor(c.second);
  const int64_t sec = days * kSecondsPerDay + c.hour * 3600 + c.minute * 60 + static_cast<int64_t>(whole);
  return GpsTime::from_seconds(sec, c.second - whole);
}

CalendarTime naive_to_calendar(const GpsTime& t) {
  int64_t days = t.sec() / kSecondsPerDay;
  int64_t sod = t.sec() % kSecondsPerDay;
  if (sod < 0) {
    sod += kSecondsPerDay;
    --days;
  }
  CalendarTime c;
  civil_from_days(days + kGpsEpochDays, &c.year, &c.month, &c.day);
  c.hour = static_cast<int>(sod / 3600);
  c.minute = static_cast<int>((sod % 3600) / 60);
  c.second = static_cast<double>(sod % 60) + t.frac();
  return c;
}

// UTC dates (00:00:00) from which GPS-UTC takes the listed value (IERS Bulletin C history).
struct LeapEntry {
  int year, month, day, gps_minus_utc;
};
constexpr std::array<LeapEntry, 18> kLeapTable{{
    {1981, 7, 1, 1},  {1982, 7, 1, 2},  {1983, 7, 1, 3},  {1985, 7, 1, 4},  {1988, 1, 1, 5},
    {1990, 1, 1, 6},  {1991, 1, 1, 7},  {1992, 7, 1, 8},  {1993, 7, 1, 9},  {1994, 7, 1, 10},
    {1996, 1, 1, 11}, {1997, 7, 1, 12}, {1999, 1, 1, 13}, {2006, 1, 1, 14}, {2009, 1, 1, 15},
    {2012, 7, 1, 16}, {2015, 7, 1, 17}, {2017, 1, 1, 18},
}};
// IERS Bulletin C 70 (July 2025) announced no leap second at the end of December 2025; the table is
// therefore complete up to the next possible insertion date, 2026-06-30 23:59:59 UTC.
constexpr CalendarTime kLeapValidUntil{2026, 6, 30, 23, 59, 59.0};

// GPST second at which the leap entry takes effect (its UTC 00:00:00 plus the new offset).
GpsTime leap_effective_gpst(const LeapEntry& e) {
  return naive_from_calendar(CalendarTime{e.year, e.month, e.day, 0, 0, 0.0}) + e.gps_minus_utc;
}

}  // namespace

namespace {
constexpr int64_t kMaxGpsSecondsInt = static_cast<int64_t>(kMaxGpsSeconds);
bool in_range(double seconds) { return std::isfinite(seconds) && std::abs(seconds) <= kMaxGpsSeconds; }
[[noreturn]] void out_of_range(const char* what, double value) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "time out of range: %s = %.6g (allowed: +-%.0e s from the GPS epoch)", what, value, kMaxGpsSeconds);
  throw Error(buf);
}
}  // namespace

GpsTime GpsTime::from_seconds(int64_t sec, double frac) {
  if (!in_range(frac)) out_of_range("fraction", frac);
  if (sec > kMaxGpsSecondsInt || sec < -kMaxGpsSecondsInt) out_of_range("seconds", static_cast<double>(sec));
  const double whole = std::floor(frac);
  GpsTime t;
  t.sec_ = sec + static_cast<int64_t>(whole);
  t.frac_ = frac - whole;
  if (t.frac_ >= 1.0) {  // floor rounding at the edge (frac = 1 - eps/2)
    t.frac_ = 0.0;
    ++t.sec_;
  }
  return t;
}

GpsTime GpsTime::from_week_tow(int week, double tow) {
  return from_seconds(static_cast<int64_t>(week) * kSecondsPerWeek, tow);
}

std::optional<GpsTime> GpsTime::checked_from_seconds(double seconds) {
  if (!in_range(seconds)) return std::nullopt;
  const double whole = std::floor(seconds);
  return from_seconds(static_cast<int64_t>(whole), seconds - whole);
}

std::optional<GpsTime> GpsTime::checked_from_week_tow(double week, double tow) {
  if (!std::isfinite(week) || !std::isfinite(tow) || std::floor(week) != week) return std::nullopt;
  if (!in_range(week * kSecondsPerWeek) || !in_range(tow) || !in_range(week * kSecondsPerWeek + tow)) return std::nullopt;
  return from_week_tow(static_cast<int>(week), tow);
}

std::optional<GpsTime> GpsTime::checked_plus(double dt) const {
  if (!in_range(dt) || !in_range(static_cast<double>(sec_) + dt)) return std::nullopt;
  return *this + dt;
}

int GpsTime::week() const {
  int64_t w = sec_ / kSecondsPerWeek;
  if (sec_ % kSecondsPerWeek < 0) --w;
  return static_cast<int>(w);
}

double GpsTime::tow() const {
  return static_cast<double>(sec_ - static_cast<int64_t>(week()) * kSecondsPerWeek) + frac_;
}

GpsTime GpsTime::operator+(double dt) const {
  if (!in_range(dt)) out_of_range("time difference", dt);
  const double whole = std::floor(dt);
  return from_seconds(sec_ + static_cast<int64_t>(whole), frac_ + (dt - whole));
}

GpsTime gpst_from_calendar(const CalendarTime& c) { return naive_from_calendar(c); }
CalendarTime calendar_from_gpst(const GpsTime& t) { return naive_to_calendar(t); }

int gps_minus_utc(const GpsTime& t) {
  for (auto it = kLeapTable.rbegin(); it != kLeapTable.rend(); ++it) {
    if (t >= leap_effective_gpst(*it)) return it->gps_minus_utc;
  }
  return 0;
}

CalendarTime leap_table_valid_until() { return kLeapValidUntil; }

bool leap_table_covers(const GpsTime& t) {
  return t <= gpst_from_utc(kLeapValidUntil) + 1.0;
}

GpsTime gpst_from_utc(const CalendarTime& utc) {
  if (utc.second >= 60.0) {  // inside an inserted leap second 23:59:60
    CalendarTime prev = utc;
    prev.second -= 1.0;
    return gpst_from_utc(prev) + 1.0;
  }
  const GpsTime naive = naive_from_calendar(utc);
  int offset = 0;
  for (auto it = kLeapTable.rbegin(); it != kLeapTable.rend(); ++it) {
    if (naive >= naive_from_calendar(CalendarTime{it->year, it->month, it->day, 0, 0, 0.0})) {
      offset = it->gps_minus_utc;
      break;
    }
  }
  return naive + offset;
}

CalendarTime utc_from_gpst(const GpsTime& t) {
  for (const auto& e : kLeapTable) {
    const GpsTime eff = leap_effective_gpst(e);
    if (t >= eff - 1.0 && t < eff) {  // the inserted second, written 23:59:60
      CalendarTime c = naive_to_calendar(t - e.gps_minus_utc);
      c.second += 1.0;
      return c;
    }
  }
  return naive_to_calendar(t - gps_minus_utc(t));
}

GpsTime gpst_from_bdt(int bdt_week, double bdt_sow) {
  return GpsTime::from_week_tow(bdt_week + kBeidouWeekOffset, bdt_sow) - kBdtMinusGpst;
}

void bdt_from_gpst(const GpsTime& t, int* bdt_week, double* bdt_sow) {
  const GpsTime b = t + kBdtMinusGpst;
  *bdt_week = b.week() - kBeidouWeekOffset;
  *bdt_sow = b.tow();
}

GpsTime gpst_from_glonasst(const CalendarTime& glot) {
  if (glot.second >= 60.0) {
    CalendarTime prev = glot;
    prev.second -= 1.0;
    return gpst_from_glonasst(prev) + 1.0;
  }
  return gpst_from_utc(naive_to_calendar(naive_from_calendar(glot) - 10800.0));
}

CalendarTime glonasst_from_gpst(const GpsTime& t) {
  CalendarTime utc = utc_from_gpst(t);
  if (utc.second >= 60.0) {
    utc.second -= 1.0;
    CalendarTime c = naive_to_calendar(naive_from_calendar(utc) + 10800.0);
    c.second += 1.0;
    return c;
  }
  return naive_to_calendar(naive_from_calendar(utc) + 10800.0);
}

int day_of_year(int year, int month, int day) {
  return static_cast<int>(days_from_civil(year, month, day) - days_from_civil(year, 1, 1)) + 1;
}

double mjd_from_calendar(const CalendarTime& c) {
  const int64_t days = days_from_civil(c.year, c.month, c.day) - days_from_civil(1858, 11, 17);
  return static_cast<double>(days) + (c.hour * 3600.0 + c.minute * 60.0 + c.second) / kSecondsPerDay;
}

CalendarTime calendar_from_mjd(double mjd) {
  const double day = std::floor(mjd);
  const int64_t days = static_cast<int64_t>(day) + days_from_civil(1858, 11, 17) - kGpsEpochDays;
  return naive_to_calendar(GpsTime::from_seconds(days * kSecondsPerDay, (mjd - day) * kSecondsPerDay));
}

std::string to_string(const GpsTime& t, int decimals) {
  const double scale = std::pow(10.0, decimals);
  const GpsTime r = GpsTime::from_seconds(t.sec(), std::round(t.frac() * scale) / scale);
  const CalendarTime c = naive_to_calendar(r);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02d %02d:%02d:%0*.*f", c.year, c.month, c.day, c.hour, c.minute,
                decimals > 0 ? decimals + 3 : 2, decimals, c.second);
  return buf;
}

}  // namespace gilnav
