#include "pose/params/parameter_set.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <utility>

#include "pose/core/error.hpp"
#include "pose/core/file_io.hpp"
#include "pose/core/types.hpp"

namespace pose::params {
namespace internal {
// engine/profiles/*.yaml, embedded by CMake (builtin_profiles.cpp in the build folder).
const std::vector<std::pair<std::string, std::string>>& builtinProfileTexts();
}  // namespace internal

namespace {

std::string at(const std::string& source, const YAML::Node& node) {
  return source + ":" + std::to_string(node.Mark().line + 1);
}

/// Walks a mapping, appending "prefix.key" entries; a repeated key is an error.
template <class Emit>
void walk(const YAML::Node& map, const std::string& prefix, const std::string& source, Emit&& emit) {
  std::map<std::string, int> seen;  // key -> line
  for (const auto& kv : map) {
    const int line = kv.first.Mark().line + 1;
    // A complex key ("? [a, b]: ..." or a mapping as a key) has no name: refuse it here,
    // where as<std::string>() would throw yaml-cpp's untyped bad conversion (fuzz finding).
    if (!kv.first.IsScalar()) {
      throw FormatError(source + ":" + std::to_string(line) + ": a parameter key under '" + prefix +
                        "' is not a plain name");
    }
    const std::string key = kv.first.Scalar();
    if (const auto it = seen.find(key); it != seen.end()) {
      throw FormatError(source + ":" + std::to_string(line) + ": '" + prefix + key + "' is given twice (first on line " +
                        std::to_string(it->second) + ")");
    }
    seen.emplace(key, line);
    if (kv.second.IsMap()) {
      walk(kv.second, prefix + key + ".", source, emit);
    } else {
      emit(prefix + key, kv.first, kv.second);
    }
  }
}

bool parseNumber(const YAML::Node& n, double* out) {
  if (!n.IsScalar()) return false;
  const std::string& s = n.Scalar();
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

}  // namespace

std::map<std::string, ParameterSet::Entry> ParameterSet::flatten(const std::string& yaml_text,
                                                                 const std::string& source, std::string* base,
                                                                 std::string* name) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw FormatError(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  std::map<std::string, Entry> out;
  if (root.IsNull()) return out;
  if (!root.IsMap()) throw FormatError(source + ": a parameter file is a mapping of keys to values");
  walk(root, "", source, [&](const std::string& key, const YAML::Node& key_node, const YAML::Node& value) {
    const std::string where = at(source, key_node);
    if (key == "base" || key == "profile") {
      if (!value.IsScalar()) throw FormatError(where + ": '" + key + "' must be a profile name");
      (key == "base" ? *base : *name) = value.Scalar();
      return;
    }
    Entry e;
    e.origin = where;
    if (value.IsSequence()) {
      e.kind = Kind::kList;
      for (size_t i = 0; i < value.size(); ++i) {
        double v = 0.0;
        if (!parseNumber(value[i], &v)) {
          throw FormatError(where + ": '" + key + "' item " + std::to_string(i + 1) + " is not a finite number");
        }
        e.list.push_back(v);
      }
    } else if (value.IsScalar()) {
      double v = 0.0;
      if (parseNumber(value, &v)) {
        e.kind = Kind::kNumber;
        e.number = v;
      } else {
        e.kind = Kind::kText;
        e.text = value.Scalar();
      }
    } else {
      throw FormatError(where + ": '" + key + "' has no value");
    }
    out.emplace(key, std::move(e));
  });
  return out;
}

std::vector<std::string> ParameterSet::builtinNames() {
  std::vector<std::string> names;
  for (const auto& [name, text] : internal::builtinProfileTexts()) names.push_back(name);
  return names;
}

ParameterSet ParameterSet::builtin(const std::string& name) {
  for (const auto& [n, text] : internal::builtinProfileTexts()) {
    if (n == name) return parse(text, "engine/profiles/" + n + ".yaml");
  }
  std::string list;
  for (const std::string& n : builtinNames()) list += (list.empty() ? "" : ", ") + n;
  throw InvalidArgument("parameter profile '" + name + "' is not known (" + list + ")");
}

ParameterSet ParameterSet::parse(const std::string& yaml_text, const std::string& source) {
  std::string base, name;
  std::map<std::string, Entry> own = flatten(yaml_text, source, &base, &name);
  ParameterSet set;
  if (base.empty()) {
    set.entries_ = std::move(own);
  } else {
    set = builtin(base);
    set.overrideFrom(yaml_text, source);
  }
  set.name_ = !name.empty() ? name : (!base.empty() ? base : std::filesystem::path(source).stem().string());
  return set;
}

void ParameterSet::overrideFrom(const std::string& yaml_text, const std::string& source) {
  std::string base, name;
  const std::map<std::string, Entry> own = flatten(yaml_text, source, &base, &name);
  for (const auto& [key, e] : own) {  // check everything before changing anything
    const auto it = entries_.find(key);
    if (it == entries_.end()) {
      throw FormatError(e.origin + ": unknown parameter '" + key + "' (profile '" + name_ +
                        "' defines it nowhere; see engine/profiles/sim.yaml for the keys)");
    }
    if (it->second.kind != e.kind) {
      static const char* kKinds[] = {"a number", "a list of numbers", "a text"};
      throw FormatError(e.origin + ": '" + key + "' must be " + kKinds[static_cast<int>(it->second.kind)] +
                        " (as in " + it->second.origin + ")");
    }
  }
  for (const auto& [key, e] : own) entries_[key] = e;
}

void ParameterSet::overrideFromFile(const std::filesystem::path& file) {
  overrideFrom(readWholeFile(file, "parameter file", kMaxTextFileBytes), file.string());
}

void ParameterSet::setNumber(const std::string& key, double value, const std::string& source) {
  const auto it = entries_.find(key);
  if (it == entries_.end() || it->second.kind != Kind::kNumber) {
    throw InvalidArgument(source + ": '" + key + "' is not a numeric parameter of profile '" + name_ + "'");
  }
  if (!std::isfinite(value)) throw InvalidArgument(source + ": '" + key + "' must be finite");
  it->second.number = value;
  it->second.origin = source;
}

std::vector<std::string> ParameterSet::keys() const {
  std::vector<std::string> k;
  for (const auto& [key, e] : entries_) k.push_back(key);
  return k;
}

std::string ParameterSet::origin(const std::string& key) const {
  const auto it = entries_.find(key);
  return it == entries_.end() ? std::string() : it->second.origin;
}

const ParameterSet::Entry& ParameterSet::entry(const std::string& key, Kind kind) const {
  const auto it = entries_.find(key);
  if (it == entries_.end()) throw InvalidArgument("parameter '" + key + "' is not in profile '" + name_ + "'");
  if (it->second.kind != kind) {
    static const char* kKinds[] = {"a number", "a list of numbers", "a text"};
    throw InvalidArgument("parameter '" + key + "' (" + it->second.origin + ") must be " +
                          kKinds[static_cast<int>(kind)]);
  }
  return it->second;
}

double ParameterSet::number(const std::string& key) const { return entry(key, Kind::kNumber).number; }

int ParameterSet::integer(const std::string& key) const {
  const Entry& e = entry(key, Kind::kNumber);
  if (e.number != std::floor(e.number) || std::abs(e.number) > 1e9) {
    throw InvalidArgument("parameter '" + key + "' (" + e.origin + ") must be a whole number");
  }
  return static_cast<int>(e.number);
}

std::vector<double> ParameterSet::numbers(const std::string& key) const { return entry(key, Kind::kList).list; }

const std::string& ParameterSet::text(const std::string& key) const { return entry(key, Kind::kText).text; }

double ParameterReader::number(const std::string& key) {
  read_.insert(key);
  return set_.number(key);
}
int ParameterReader::integer(const std::string& key) {
  read_.insert(key);
  return set_.integer(key);
}
std::vector<double> ParameterReader::numbers(const std::string& key) {
  read_.insert(key);
  return set_.numbers(key);
}
std::vector<double> ParameterReader::radians(const std::string& key) {
  std::vector<double> v = numbers(key);
  for (double& x : v) x *= kDegToRad;
  return v;
}
double ParameterReader::radian(const std::string& key) { return number(key) * kDegToRad; }

namespace {

std::string bound(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void requireIn(const ParameterSet& set, const std::string& key, double v, double lo, double hi) {
  if (v >= lo && v <= hi) return;  // false for NaN
  throw InvalidArgument("parameter '" + key + "' (" + set.origin(key) + ") = " + bound(v) + " must lie in [" +
                        bound(lo) + ", " + bound(hi) + "]");
}

}  // namespace

double ParameterReader::number(const std::string& key, double lo, double hi) {
  const double v = number(key);
  requireIn(set_, key, v, lo, hi);
  return v;
}

int ParameterReader::integer(const std::string& key, int lo, int hi) {
  const int v = integer(key);
  requireIn(set_, key, v, lo, hi);
  return v;
}

std::vector<double> ParameterReader::numbers(const std::string& key, double lo, double hi, size_t max_count) {
  std::vector<double> v = numbers(key);
  if (v.empty() || v.size() > max_count) {
    throw InvalidArgument("parameter '" + key + "' (" + set_.origin(key) + ") has " + std::to_string(v.size()) +
                          " values (from 1 to " + std::to_string(max_count) + ")");
  }
  for (const double x : v) requireIn(set_, key, x, lo, hi);
  return v;
}

std::vector<double> ParameterReader::radians(const std::string& key, double lo_deg, double hi_deg, size_t max_count) {
  std::vector<double> v = numbers(key, lo_deg, hi_deg, max_count);
  for (double& x : v) x *= kDegToRad;
  return v;
}

double ParameterReader::radian(const std::string& key, double lo_deg, double hi_deg) {
  return number(key, lo_deg, hi_deg) * kDegToRad;
}
const std::string& ParameterReader::text(const std::string& key) {
  read_.insert(key);
  return set_.text(key);
}

std::vector<std::string> ParameterReader::unread() const {
  std::vector<std::string> out;
  for (const std::string& k : set_.keys()) {
    if (read_.count(k) == 0) out.push_back(k);
  }
  return out;
}

}  // namespace pose::params
