#pragma once
/// Parameter profiles: the values every module's Options are built from, loaded from the
/// YAML files shipped in engine/profiles/ (`sim`, `real`: DESIGN.md §4) and overridden by a
/// user's file (`pose sim --params FILE`) or a command-line flag. Keys are dotted paths of
/// the YAML's nested maps ("posture.pitches_deg"); a value is a number, a list of numbers
/// or a text. Units are in the key names; angles are degrees in files, radians in code.
///
/// Every key is defined exactly once, in the profile that introduces it: `sim.yaml` defines
/// them all, `real.yaml` says `base: sim` and overrides some. A key that is not defined in
/// the base, a key given twice, or a value of another kind than the base's is an error
/// that names the file and line.
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace pose::params {

class ParameterSet {
 public:
  /// The shipped profile `name` (embedded in the library at build time, so an installed
  /// engine has its profiles). Throws InvalidArgument naming the available ones.
  static ParameterSet builtin(const std::string& name);
  /// Names of the shipped profiles.
  static std::vector<std::string> builtinNames();
  /// A profile file: with `base: NAME`, the shipped profile NAME overridden by the file's
  /// keys; without, the file defines every key itself. `profile: NAME` names the result.
  static ParameterSet parse(const std::string& yaml_text, const std::string& source);

  /// Overrides existing keys from a YAML text of the same shape (nested maps). Throws
  /// FormatError "<source>:<line>: ..." for an unknown key, a wrong kind or bad YAML; the
  /// set is unchanged then.
  void overrideFrom(const std::string& yaml_text, const std::string& source);
  /// Reads the file and overrides from it; throws IoError when it cannot be read.
  void overrideFromFile(const std::filesystem::path& file);
  /// Overrides one number (a command-line flag); throws InvalidArgument for an unknown key
  /// or one that is not a number. `source` names the flag in later messages.
  void setNumber(const std::string& key, double value, const std::string& source);

  const std::string& name() const { return name_; }
  std::vector<std::string> keys() const;
  bool has(const std::string& key) const { return entries_.count(key) > 0; }
  /// Where a key's value was set: "<file>:<line>" or the flag.
  std::string origin(const std::string& key) const;

  /// Typed reads; each throws InvalidArgument naming the key and its origin when the key
  /// is missing or of another kind (integer(): also when not a whole number).
  double number(const std::string& key) const;
  int integer(const std::string& key) const;
  std::vector<double> numbers(const std::string& key) const;
  const std::string& text(const std::string& key) const;

 private:
  enum class Kind { kNumber, kList, kText };
  struct Entry {
    Kind kind = Kind::kNumber;
    double number = 0.0;
    std::vector<double> list;
    std::string text;
    std::string origin;
  };
  const Entry& entry(const std::string& key, Kind kind) const;
  static std::map<std::string, Entry> flatten(const std::string& yaml_text, const std::string& source,
                                              std::string* base, std::string* name);

  std::string name_;
  std::map<std::string, Entry> entries_;
};

/// Reads a ParameterSet and remembers which keys were read, so that a builder can prove it
/// used every parameter (a key nobody reads is a defect of the profile or the builder).
/// Not thread-safe.
class ParameterReader {
 public:
  explicit ParameterReader(const ParameterSet& set) : set_(set) {}
  double number(const std::string& key);
  int integer(const std::string& key);
  std::vector<double> numbers(const std::string& key);
  /// numbers(key) converted from degrees to radians.
  std::vector<double> radians(const std::string& key);
  /// number(key) converted from degrees to radians (key * kDegToRad).
  double radian(const std::string& key);

  /// The same reads with the key's domain (bounds inclusive, in the file's units: degrees
  /// for the radian reads): a value outside, a NaN, or a list with no value or more than
  /// `max_count` is refused with InvalidArgument "parameter 'KEY' (ORIGIN) = V must lie in
  /// [lo, hi]". Every value a profile feeds into a size, a count or a step has a domain,
  /// so no file or OpenSession.parameters_yaml can ask for unbounded memory or time.
  double number(const std::string& key, double lo, double hi);
  int integer(const std::string& key, int lo, int hi);
  std::vector<double> numbers(const std::string& key, double lo, double hi, size_t max_count);
  std::vector<double> radians(const std::string& key, double lo_deg, double hi_deg, size_t max_count);
  double radian(const std::string& key, double lo_deg, double hi_deg);
  const std::string& text(const std::string& key);
  /// Keys of the set this reader never read.
  std::vector<std::string> unread() const;
  const ParameterSet& set() const { return set_; }

 private:
  const ParameterSet& set_;
  std::set<std::string> read_;
};

}  // namespace pose::params
