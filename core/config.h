#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"

// Typed configuration. Each module owns an options struct listing its fields once, in
//
//   template <class V> void visit(V& v) {
//     v.field("fast_threshold", fast_threshold, "FAST intensity threshold", Check::positive());
//     v.section("selector", selector);
//   }
//
// and the visitors below read it from YAML (rejecting unknown keys and values out of range,
// naming the file and line), and print it back as YAML that reads back to the same values.
namespace sirvio {

// A constraint on one config value; violation() is empty when the value is allowed.
struct Check {
  std::optional<double> min, max;
  bool min_open = false, max_open = false;
  std::vector<std::string> one_of;

  static Check any() { return {}; }
  static Check positive() { return {0.0, std::nullopt, true, false, {}}; }
  static Check nonNegative() { return {0.0, std::nullopt, false, false, {}}; }
  static Check atLeast(double lo) { return {lo, std::nullopt, false, false, {}}; }
  static Check between(double lo, double hi) { return {lo, hi, false, false, {}}; }
  static Check oneOf(std::vector<std::string> names) {
    Check c;
    c.one_of = std::move(names);
    return c;
  }

  std::string violation(double value) const;
  std::string violation(const std::string& value) const;
  std::string violation(bool) const { return {}; }
  template <int N>
  std::string violation(const Eigen::Matrix<double, N, 1>& v) const {
    for (int i = 0; i < N; ++i)
      if (auto why = violation(v[i]); !why.empty()) return why;
    return {};
  }
  std::string violation(const std::vector<double>& v) const;
  std::string violation(const Eigen::Isometry3d&) const { return {}; }
};

// Reads one YAML map into an options struct through its visit(). Missing keys keep their
// defaults; a key of the wrong type, a value failing its Check, or a key no field claims is
// an Error naming the file, the line and the dotted key.
class ConfigReader {
 public:
  ConfigReader(YAML::Node node, std::string file, std::string path);

  void field(const char* key, double& value, const char* doc, Check check = Check::any());
  void field(const char* key, int& value, const char* doc, Check check = Check::any());
  void field(const char* key, uint64_t& value, const char* doc, Check check = Check::any());
  void field(const char* key, bool& value, const char* doc, Check check = Check::any());
  void field(const char* key, std::string& value, const char* doc, Check check = Check::any());
  void field(const char* key, Eigen::Vector2d& value, const char* doc, Check check = Check::any());
  void field(const char* key, Eigen::Vector3d& value, const char* doc, Check check = Check::any());
  void field(const char* key, Eigen::Vector4d& value, const char* doc, Check check = Check::any());
  void field(const char* key, std::vector<double>& value, const char* doc,
             Check check = Check::any());
  // A rigid transform as 16 numbers, row-major 4×4 (EuRoC's T_BS layout); the rotation must
  // be orthonormal and the last row [0 0 0 1].
  void field(const char* key, Eigen::Isometry3d& value, const char* doc,
             Check check = Check::any());

  template <class Options>
  void section(const char* key, Options& options) {
    claim(key);
    YAML::Node child = node_[key];
    if (!child) return;
    if (!child.IsMap()) fail(child, std::string(key), "expected a map of settings");
    ConfigReader reader(child, file_, dotted(key));
    options.visit(reader);
    reader.rejectUnknownKeys();
  }

  // Throws for the first key of this map that no field() or section() claimed.
  void rejectUnknownKeys() const;

 private:
  template <class T>
  void readScalar(const char* key, T& value, const Check& check, const char* type_name);
  void claim(const char* key);
  std::string dotted(const std::string& key) const;
  [[noreturn]] void fail(const YAML::Node& at, const std::string& key,
                         const std::string& reason) const;

  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::set<std::string> claimed_;
};

// Prints an options struct as commented YAML (one "key: value  # doc" a line) that
// ConfigReader reads back to the same values.
class ConfigPrinter {
 public:
  explicit ConfigPrinter(int indent = 0) : indent_(indent) {}

  template <class T>
  void field(const char* key, const T& value, const char* doc, Check = Check::any()) {
    line(key, format(value), doc);
  }
  template <class Options>
  void section(const char* key, const Options& options) {
    out_ << std::string(indent_, ' ') << key << ":\n";
    ConfigPrinter child(indent_ + 2);
    const_cast<Options&>(options).visit(child);
    out_ << child.str();
  }
  std::string str() const { return out_.str(); }

 private:
  void line(const char* key, const std::string& value, const char* doc);
  static std::string format(double v);
  static std::string format(int v) { return std::to_string(v); }
  static std::string format(uint64_t v) { return std::to_string(v); }
  static std::string format(bool v) { return v ? "true" : "false"; }
  static std::string format(const std::string& v);
  static std::string format(const std::vector<double>& v);
  template <int N>
  static std::string format(const Eigen::Matrix<double, N, 1>& v) {
    return format(std::vector<double>(v.data(), v.data() + N));
  }
  static std::string format(const Eigen::Isometry3d& T);

  int indent_;
  std::ostringstream out_;
};

// A parsed YAML config file. Its top level holds one section per module; a top-level key
// that is no known section is an Error, so a misspelt section never goes unnoticed.
class ConfigFile {
 public:
  static ConfigFile load(const std::string& path);
  static ConfigFile fromString(const std::string& yaml, const std::string& name = "<string>");

  static const std::vector<std::string>& knownSections();

  // Reads the named section into options (defaults stay where the section is silent).
  // An error in a value given by set() names the --set assignment instead of a file line.
  template <class Options>
  void read(const char* section, Options& options) const {
    YAML::Node child = root_[section];
    if (!child) return;
    if (!child.IsMap())
      throw Error(file_, child.Mark().line + 1, std::string(section) + ": expected a map");
    try {
      ConfigReader reader(child, file_, section);
      options.visit(reader);
      reader.rejectUnknownKeys();
    } catch (const Error& e) {
      rethrowForOverride(e);
      throw;
    }
  }

  // Overrides one key, "section.key[.key...]=value" (the command line's --set): the value is
  // parsed as YAML (a number, a string, true/false, or a list such as [1, 2, 3]) and replaces
  // or adds the key; read() then checks it exactly as it checks the file's values (type,
  // range, unknown key). Error for a malformed assignment, an unknown section, or a path
  // through a key that is not a map.
  void set(const std::string& assignment);

  const std::string& file() const { return file_; }
  const YAML::Node& root() const { return root_; }

 private:
  ConfigFile(YAML::Node root, std::string file);
  void rethrowForOverride(const Error& e) const;

  YAML::Node root_;
  std::string file_;
  std::vector<std::pair<std::string, std::string>> overrides_;  // dotted key, assignment
};

// Options as commented YAML under a section heading.
template <class Options>
std::string printConfig(const char* section, const Options& options) {
  ConfigPrinter printer;
  printer.section(section, options);
  return printer.str();
}

}  // namespace sirvio
