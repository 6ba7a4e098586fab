// PCD v0.7 reader/writer and the scan index CSV (see point_cloud.hpp).
#include "gilnav/io/point_cloud.hpp"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "gilnav/core/error.hpp"
#include "point_fields.hpp"

namespace gilnav {
namespace {

void put_le(std::string& out, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
std::uint64_t get_le(const unsigned char* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}
std::uint32_t float_bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

struct Field {
  std::string name;
  int size = 4, count = 1;
  char type = 'F';
  size_t offset = 0;
};

// Value of a binary field as double (little-endian; PCD TYPE F / I / U).
double binary_value(const unsigned char* p, const Field& f) {
  return point_fields::decode(p, f.size, f.type == 'F' ? 'f' : f.type == 'U' ? 'u' : 'i', false);
}

using point_fields::assign;

int slot_of(const std::string& name) {
  static const char* names[] = {"x", "y", "z", "intensity", "ring", "time"};
  for (int i = 0; i < 6; ++i)
    if (name == names[i]) return i;
  return -1;
}

}  // namespace

void write_pcd_binary(const std::string& path, const std::vector<PointXYZIRT>& points) {
  const size_t n = points.size();
  std::string out =
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION .7\nFIELDS x y z intensity ring time\n"
      "SIZE 4 4 4 4 2 4\nTYPE F F F F U F\nCOUNT 1 1 1 1 1 1\nWIDTH " + std::to_string(n) +
      "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) + "\nDATA binary\n";
  out.reserve(out.size() + 22 * n);
  for (const auto& p : points) {
    put_le(out, float_bits(p.x), 4);
    put_le(out, float_bits(p.y), 4);
    put_le(out, float_bits(p.z), 4);
    put_le(out, float_bits(p.intensity), 4);
    put_le(out, p.ring, 2);
    put_le(out, float_bits(p.time), 4);
  }
  std::ofstream f(path, std::ios::binary);
  if (!f) throw Error("cannot write " + path);
  f.write(out.data(), static_cast<std::streamsize>(out.size()));
  if (!f) throw Error("write failed: " + path);
}

// LZF decompression (the liblzf format PCL's binary_compressed uses): control byte c < 32 copies c + 1
// literal bytes; otherwise a back reference of length (c >> 5) + 2 (7: plus the next byte) at offset
// ((c & 31) << 8) + next byte + 1 behind the output. False when the data is inconsistent.
static bool lzf_decompress(const unsigned char* in, size_t in_len, unsigned char* out, size_t out_len) {
  size_t ip = 0, op = 0;
  while (ip < in_len) {
    const unsigned c = in[ip++];
    if (c < 32) {
      const size_t len = c + 1;
      if (ip + len > in_len || op + len > out_len) return false;
      std::memcpy(out + op, in + ip, len);
      ip += len;
      op += len;
    } else {
      size_t len = c >> 5;
      if (len == 7) {
        if (ip >= in_len) return false;
        len += in[ip++];
      }
      len += 2;
      if (ip >= in_len) return false;
      const size_t back = ((c & 31u) << 8) + in[ip++] + 1;
      if (back > op || op + len > out_len) return false;
      for (size_t k = 0; k < len; ++k, ++op) out[op] = out[op - back];
    }
  }
  return op == out_len;
}

std::vector<PointXYZIRT> read_pcd(const std::string& path) { return read_pcd(path, nullptr, nullptr); }

std::vector<PointXYZIRT> read_pcd(const std::string& path, bool* has_ring, bool* has_time) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error("cannot open " + path);
  std::vector<Field> fields;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  long long width = -1, height = 1, points = -1;
  std::string data, line;
  int line_no = 0;
  while (data.empty() && std::getline(f, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string key, tok;
    ss >> key;
    std::vector<std::string> v;
    while (ss >> tok) v.push_back(tok);
    try {
      if (key == "VERSION") {
      } else if (key == "FIELDS") {
        for (const auto& name : v) fields.push_back({name});
      } else if (key == "SIZE") {
        for (const auto& t : v) sizes.push_back(std::stoi(t));
      } else if (key == "TYPE") {
        for (const auto& t : v) types.push_back(t.empty() ? '?' : t[0]);
      } else if (key == "COUNT") {
        for (const auto& t : v) counts.push_back(std::stoi(t));
      } else if (key == "WIDTH" && v.size() == 1) {
        width = std::stoll(v[0]);
      } else if (key == "HEIGHT" && v.size() == 1) {
        height = std::stoll(v[0]);
      } else if (key == "VIEWPOINT") {
      } else if (key == "POINTS" && v.size() == 1) {
        points = std::stoll(v[0]);
      } else if (key == "DATA" && v.size() == 1) {
        data = v[0];
      } else {
        throw ParseError(path, line_no, "unexpected PCD header line '" + line + "'");
      }
    } catch (const std::logic_error&) {
      throw ParseError(path, line_no, "bad number in PCD header line '" + line + "'");
    }
  }
  if (data.empty()) throw ParseError(path, line_no, "PCD header without a DATA line");
  if (fields.empty()) throw ParseError(path, 0, "PCD header without FIELDS");
  if (sizes.size() != fields.size() || types.size() != fields.size())
    throw ParseError(path, 0, "PCD SIZE/TYPE do not match FIELDS");
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (counts.size() != fields.size()) throw ParseError(path, 0, "PCD COUNT does not match FIELDS");
  if (points < 0) points = width * height;
  if (points < 0 || width * height != points) throw ParseError(path, 0, "PCD WIDTH * HEIGHT differs from POINTS");
  size_t record = 0;
  bool have_xyz[3] = {false, false, false};
  for (size_t i = 0; i < fields.size(); ++i) {
    Field& fd = fields[i];
    fd.size = sizes[i];
    fd.type = types[i];
    fd.count = counts[i];
    fd.offset = record;
    const bool ok = (fd.type == 'F' && (fd.size == 4 || fd.size == 8)) ||
                    ((fd.type == 'U' || fd.type == 'I') && (fd.size == 1 || fd.size == 2 || fd.size == 4 || fd.size == 8));
    if (!ok || fd.count < 1) throw ParseError(path, 0, "PCD field '" + fd.name + "' has an unsupported SIZE/TYPE/COUNT");
    record += static_cast<size_t>(fd.size) * fd.count;
    const int s = slot_of(fd.name);
    if (s >= 0 && s < 3) have_xyz[s] = true;
  }
  if (!have_xyz[0] || !have_xyz[1] || !have_xyz[2]) throw ParseError(path, 0, "PCD without fields x y z");

  std::vector<PointXYZIRT> out(static_cast<size_t>(points));
  if (has_ring) *has_ring = false;
  if (has_time) *has_time = false;
  for (const auto& fd : fields) {
    if (slot_of(fd.name) == 4 && has_ring) *has_ring = true;
    if (slot_of(fd.name) == 5 && has_time) *has_time = true;
  }
  std::vector<int> slots;  // slot of each field, looked up once (not per point)
  for (const auto& fd : fields) slots.push_back(slot_of(fd.name));
  if (data == "binary_compressed") {
    // uint32 compressed size, uint32 uncompressed size, LZF data; fields stored one after another
    // (all x, then all y, ...).
    unsigned char sz[8];
    f.read(reinterpret_cast<char*>(sz), 8);
    if (f.gcount() != 8) throw ParseError(path, 0, "PCD binary_compressed data truncated (no size words)");
    const size_t csize = get_le(sz, 4), usize = get_le(sz + 4, 4);
    if (usize != record * out.size())
      throw ParseError(path, 0, "PCD binary_compressed size " + std::to_string(usize) + " differs from POINTS * record (" +
                                    std::to_string(record * out.size()) + ")");
    std::vector<unsigned char> cbuf(csize), buf(usize);
    f.read(reinterpret_cast<char*>(cbuf.data()), static_cast<std::streamsize>(csize));
    if (static_cast<size_t>(f.gcount()) != csize)
      throw ParseError(path, 0, "PCD binary_compressed data truncated (" + std::to_string(f.gcount()) + " of " +
                                    std::to_string(csize) + " bytes)");
    if (usize > 0 && !lzf_decompress(cbuf.data(), csize, buf.data(), usize))
      throw ParseError(path, 0, "PCD binary_compressed data is corrupt (LZF)");
    size_t base = 0;
    for (const auto& fd : fields) {
      const int s = slot_of(fd.name);
      const size_t stride = static_cast<size_t>(fd.size) * fd.count;
      if (s >= 0) {
        Field one = fd;
        for (size_t k = 0; k < out.size(); ++k) assign(out[k], s, binary_value(&buf[base + k * stride], one));
      }
      base += stride * out.size();
    }
  } else if (data == "binary") {
    std::vector<unsigned char> buf(record * out.size());
    f.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(buf.size()));
    if (static_cast<size_t>(f.gcount()) != buf.size())
      throw ParseError(path, 0, "PCD binary data truncated (" + std::to_string(f.gcount()) + " of " +
                                    std::to_string(buf.size()) + " bytes)");
    for (size_t k = 0; k < out.size(); ++k)
      for (size_t i = 0; i < fields.size(); ++i) {
        const int s = slots[i];
        if (s >= 0) assign(out[k], s, binary_value(&buf[k * record + fields[i].offset], fields[i]));
      }
  } else if (data == "ascii") {
    for (size_t k = 0; k < out.size(); ++k) {
      if (!std::getline(f, line)) throw ParseError(path, line_no, "PCD ascii data ends after " + std::to_string(k) + " points");
      ++line_no;
      std::istringstream ss(line);
      for (const auto& fd : fields) {
        const int s = slot_of(fd.name);
        for (int c = 0; c < fd.count; ++c) {
          std::string tok;
          if (!(ss >> tok)) throw ParseError(path, line_no, "PCD ascii point with too few values");
          if (s < 0 || c > 0) continue;
          try {
            assign(out[k], s, std::stod(tok));
          } catch (const std::logic_error&) {
            // "nan" is accepted by stod; anything else is malformed
            throw ParseError(path, line_no, "bad number '" + tok + "'");
          }
        }
      }
    }
  } else {
    throw ParseError(path, line_no, "unsupported PCD DATA '" + data + "' (ascii, binary and binary_compressed are read)");
  }
  return out;
}

void write_scan_index_csv(const std::string& path, const std::vector<ScanIndexEntry>& entries) {
  std::ofstream f(path);
  if (!f) throw Error("cannot write " + path);
  f << "scan,gps_week,tow_s,file\n";
  char buf[64];
  for (const auto& e : entries) {
    std::snprintf(buf, sizeof buf, "%.6f", e.tow_s);
    f << e.index << ',' << e.gps_week << ',' << buf << ',' << e.file << '\n';
  }
  if (!f) throw Error("write failed: " + path);
}

std::vector<ScanIndexEntry> read_scan_index_csv(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw Error("cannot open " + path);
  std::vector<ScanIndexEntry> out;
  std::string line;
  int line_no = 0;
  while (std::getline(f, line)) {
    ++line_no;
    if (line_no == 1 || line.empty()) continue;
    std::istringstream ss(line);
    std::string a, b, c, d;
    if (!std::getline(ss, a, ',') || !std::getline(ss, b, ',') || !std::getline(ss, c, ',') || !std::getline(ss, d))
      throw ParseError(path, line_no, "expected scan,gps_week,tow_s,file");
    try {
      out.push_back({std::stoi(a), std::stoi(b), std::stod(c), d});
    } catch (const std::logic_error&) {
      throw ParseError(path, line_no, "bad number in scan index line");
    }
  }
  return out;
}

}  // namespace gilnav
