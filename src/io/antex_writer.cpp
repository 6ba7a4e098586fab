// ANTEX 1.4 writer (see antex_writer.hpp).
#include "gilnav/io/antex_writer.hpp"

#include <cmath>

#include "gilnav/core/error.hpp"
#include "gilnav/core/strings.hpp"
#include "gilnav/io/text_file.hpp"

namespace gilnav {
namespace {

// Left-justified text padded/cut to n characters.
std::string pad(const std::string& s, size_t n) {
  std::string r = s.substr(0, n);
  r.resize(n, ' ');
  return r;
}

// A header-style line: 60 columns of content and the label.
void line(std::string& out, const std::string& content, const char* label) {
  out += pad(content, 60);
  out += label;
  out += '\n';
}

std::string epoch_fields(const GpsTime& t) {
  const CalendarTime c = calendar_from_gpst(t);
  return strprintf("%6d%6d%6d%6d%6d%13.7f", c.year, c.month, c.day, c.hour, c.minute, c.second);
}

void values(std::string& out, const std::vector<double>& v, size_t first, size_t count) {
  for (size_t i = first; i < first + count; ++i) out += strprintf("%8.2f", v[i] * 1e3);
}

}  // namespace

std::string antex_text(const AntennaSet& set, const std::vector<std::string>& comments) {
  std::string out;
  line(out, strprintf("%8.1f%12s%c", 1.4, "", 'M'), "ANTEX VERSION / SYST");
  line(out, std::string(1, set.pcv_type), "PCV TYPE / REFANT");
  for (const std::string& c : comments) line(out, c, "COMMENT");
  line(out, "", "END OF HEADER");
  for (const AntennaCalibration& a : set.antennas) {
    const int nzen = a.num_zenith(), nazi = a.num_azimuth();
    if (nzen < 1) throw Error("write_antex: antenna " + a.type + " " + a.serial + ": empty PCV grid");
    line(out, "", "START OF ANTENNA");
    if (a.sat)
      line(out, pad(a.type, 20) + pad(a.sat->str(), 20) + pad(a.svn, 10) + pad(a.cospar, 10), "TYPE / SERIAL NO");
    else
      line(out, pad(a.type, 16) + pad(a.radome.empty() ? "NONE" : a.radome, 4) + pad(a.serial, 20), "TYPE / SERIAL NO");
    line(out, pad("SIMULATED", 20) + pad("GILNAV", 20) + strprintf("%6d", 0) + "    " + pad("", 10), "METH / BY / # / DATE");
    line(out, strprintf("  %6.1f", a.dazi_deg), "DAZI");
    line(out, strprintf("  %6.1f%6.1f%6.1f", a.zen1_deg, a.zen2_deg, a.dzen_deg), "ZEN1 / ZEN2 / DZEN");
    line(out, strprintf("%6d", static_cast<int>(a.frequencies.size())), "# OF FREQUENCIES");
    if (a.valid_from) line(out, epoch_fields(*a.valid_from), "VALID FROM");
    if (a.valid_until) line(out, epoch_fields(*a.valid_until), "VALID UNTIL");
    for (const AntennaFrequency& f : a.frequencies) {
      if (f.noazi_m.size() != static_cast<size_t>(nzen) ||
          (nazi > 0 && f.grid_m.size() != static_cast<size_t>(nzen * nazi)))
        throw Error("write_antex: antenna " + a.type + " " + a.serial + " frequency " + f.code +
                    ": PCV values do not match the grid");
      line(out, "   " + pad(f.code, 3), "START OF FREQUENCY");
      line(out, strprintf("%10.2f%10.2f%10.2f", f.pco_m.x() * 1e3, f.pco_m.y() * 1e3, f.pco_m.z() * 1e3),
           "NORTH / EAST / UP");
      out += "   NOAZI";
      values(out, f.noazi_m, 0, static_cast<size_t>(nzen));
      out += '\n';
      for (int r = 0; r < nazi; ++r) {
        out += strprintf("%8.1f", r * a.dazi_deg);
        values(out, f.grid_m, static_cast<size_t>(r * nzen), static_cast<size_t>(nzen));
        out += '\n';
      }
      line(out, "   " + pad(f.code, 3), "END OF FREQUENCY");
    }
    line(out, "", "END OF ANTENNA");
  }
  return out;
}

void write_antex(const std::string& path, const AntennaSet& set, const std::vector<std::string>& comments) {
  write_text_file(path, antex_text(set, comments));
}

}  // namespace gilnav
