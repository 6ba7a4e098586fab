// Errors the library reports to its callers. The library never exits the process: it throws one of
// these, and the command line (tools/) turns it into a message and a non-zero exit status.
#pragma once

#include <stdexcept>
#include <string>

namespace gilnav {

// Any error the library reports; what() is a complete, human-readable sentence.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

// Malformed input file: names the file and the 1-based line (0 when the whole file is at fault).
class ParseError : public Error {
 public:
  ParseError(const std::string& file, int line, const std::string& what)
      : Error(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what),
        file_(file),
        line_(line) {}
  const std::string& file() const { return file_; }
  int line() const { return line_; }

 private:
  std::string file_;
  int line_;
};

// Bad configuration: names the key (dotted path) and the file it came from.
class ConfigError : public Error {
 public:
  ConfigError(const std::string& file, const std::string& key, const std::string& what)
      : Error(file + ": key '" + key + "': " + what), key_(key) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

// An option struct's value is impossible (validate() of an options struct): names the field, so a
// caller that loaded it from a configuration can name the key.
class OptionError : public Error {
 public:
  OptionError(const std::string& field, const std::string& what) : Error(what), field_(field) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

}  // namespace gilnav
