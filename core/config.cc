#include "core/config.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <limits>
#include <type_traits>

namespace sirvio {
namespace {

// A map key as text. yaml-cpp lets a key be a list or a map ("? [a, b]: 1"), which no
// setting has; as<std::string>() would throw its own exception for it.
std::string keyText(const YAML::Node& key, const std::string& file, const std::string& where) {
  if (!key.IsScalar())
    throw Error(file, key.Mark().line + 1,
                (where.empty() ? std::string() : where + ": ") + "a key must be a plain name");
  return key.Scalar();
}

std::string numberText(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}

template <class T>
std::string checkValue(const Check& check, const T& value) {
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>)
    return check.violation(static_cast<double>(value));
  else
    return check.violation(value);
}

}  // namespace

std::string Check::violation(double value) const {
  if (!std::isfinite(value)) return "must be a finite number";
  if (min && (value < *min || (min_open && value == *min)))
    return std::string("must be ") + (min_open ? "> " : ">= ") + numberText(*min);
  if (max && (value > *max || (max_open && value == *max)))
    return std::string("must be ") + (max_open ? "< " : "<= ") + numberText(*max);
  return {};
}

std::string Check::violation(const std::string& value) const {
  if (one_of.empty() || std::find(one_of.begin(), one_of.end(), value) != one_of.end())
    return {};
  std::string allowed;
  for (const auto& name : one_of) allowed += (allowed.empty() ? "" : ", ") + name;
  return "must be one of: " + allowed;
}

std::string Check::violation(const std::vector<double>& v) const {
  for (double x : v)
    if (auto why = violation(x); !why.empty()) return why;
  return {};
}

ConfigReader::ConfigReader(YAML::Node node, std::string file, std::string path)
    : node_(std::move(node)), file_(std::move(file)), path_(std::move(path)) {}

std::string ConfigReader::dotted(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void ConfigReader::claim(const char* key) { claimed_.insert(key); }

void ConfigReader::fail(const YAML::Node& at, const std::string& key,
                        const std::string& reason) const {
  throw Error(file_, at.Mark().line + 1, dotted(key) + ": " + reason);
}

template <class T>
void ConfigReader::readScalar(const char* key, T& value, const Check& check,
                              const char* type_name) {
  claim(key);
  YAML::Node n = node_[key];
  if (!n) return;
  T parsed;
  if (!n.IsScalar()) fail(n, key, std::string("expected ") + type_name);
  try {
    parsed = n.as<T>();
  } catch (const YAML::Exception&) {
    fail(n, key, std::string("expected ") + type_name + ", got '" + n.Scalar() + "'");
  }
  if (auto why = checkValue(check, parsed); !why.empty())
    fail(n, key, why + ", got " + n.Scalar());
  value = parsed;
}

void ConfigReader::field(const char* key, double& value, const char*, Check check) {
  readScalar(key, value, check, "a number");
}

void ConfigReader::field(const char* key, int& value, const char*, Check check) {
  long long wide = value;
  readScalar(key, wide, check, "an integer");
  if (wide < std::numeric_limits<int>::min() || wide > std::numeric_limits<int>::max())
    fail(node_[key], key, "integer out of range");
  value = static_cast<int>(wide);
}

void ConfigReader::field(const char* key, uint64_t& value, const char*, Check check) {
  claim(key);
  YAML::Node n = node_[key];
  if (!n) return;
  // yaml-cpp wraps negative numbers into huge unsigned ones; refuse a sign explicitly.
  if (!n.IsScalar() || n.Scalar().empty() || n.Scalar()[0] == '-')
    fail(n, key, "expected a non-negative integer, got '" + (n.IsScalar() ? n.Scalar() : "") + "'");
  readScalar(key, value, check, "a non-negative integer");
}

void ConfigReader::field(const char* key, bool& value, const char*, Check check) {
  readScalar(key, value, check, "true or false");
}

void ConfigReader::field(const char* key, std::string& value, const char*, Check check) {
  readScalar(key, value, check, "a string");
}

void ConfigReader::field(const char* key, std::vector<double>& value, const char*, Check check) {
  claim(key);
  YAML::Node n = node_[key];
  if (!n) return;
  if (!n.IsSequence()) fail(n, key, "expected a list of numbers");
  std::vector<double> parsed;
  for (const auto& item : n) {
    try {
      parsed.push_back(item.as<double>());
    } catch (const YAML::Exception&) {
      fail(item, key, "expected a number in the list, got '" +
                          (item.IsScalar() ? item.Scalar() : std::string("a non-scalar")) + "'");
    }
  }
  if (auto why = check.violation(parsed); !why.empty()) fail(n, key, why);
  value = std::move(parsed);
}

namespace {
template <int N>
void readFixedVector(ConfigReader& reader, const YAML::Node& node, const char* key,
                     Eigen::Matrix<double, N, 1>& value, const Check& check,
                     const std::function<void(const std::string&)>& fail) {
  std::vector<double> list(value.data(), value.data() + N);
  reader.field(key, list, "", check);
  if (static_cast<int>(list.size()) != N)
    fail("expected " + std::to_string(N) + " numbers, got " + std::to_string(list.size()));
  value = Eigen::Map<const Eigen::Matrix<double, N, 1>>(list.data());
}
}  // namespace

void ConfigReader::field(const char* key, Eigen::Vector2d& value, const char*, Check check) {
  readFixedVector<2>(*this, node_, key, value, check,
                     [&](const std::string& why) { fail(node_[key], key, why); });
}
void ConfigReader::field(const char* key, Eigen::Vector3d& value, const char*, Check check) {
  readFixedVector<3>(*this, node_, key, value, check,
                     [&](const std::string& why) { fail(node_[key], key, why); });
}
void ConfigReader::field(const char* key, Eigen::Vector4d& value, const char*, Check check) {
  readFixedVector<4>(*this, node_, key, value, check,
                     [&](const std::string& why) { fail(node_[key], key, why); });
}

void ConfigReader::field(const char* key, Eigen::Isometry3d& value, const char*, Check) {
  Eigen::Matrix4d M = value.matrix().transpose();  // row-major in the file
  std::vector<double> list(M.data(), M.data() + 16);
  field(key, list, "");
  if (list.size() != 16) fail(node_[key], key, "expected 16 numbers (a row-major 4x4 matrix)");
  M = Eigen::Map<const Eigen::Matrix4d>(list.data()).transpose();
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      R.determinant() < 0.0)
    fail(node_[key], key, "the rotation block is not a rotation (orthonormal, det +1)");
  if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-12)
    fail(node_[key], key, "the last row must be 0 0 0 1");
  value.matrix() = M;
}

void ConfigReader::rejectUnknownKeys() const {
  std::set<std::string> seen;
  for (const auto& item : node_) {
    const std::string key = keyText(item.first, file_, path_);
    // yaml-cpp keeps both entries of a repeated key and looks up the first: refuse it, or
    // the second value would be silently ignored.
    if (!seen.insert(key).second)
      throw Error(file_, item.first.Mark().line + 1, "duplicate key '" + dotted(key) + "'");
    if (!claimed_.count(key)) {
      std::string known;
      for (const auto& k : claimed_) known += (known.empty() ? "" : ", ") + k;
      throw Error(file_, item.first.Mark().line + 1,
                  "unknown key '" + dotted(key) + "' (known here: " + known + ")");
    }
  }
}

void ConfigPrinter::line(const char* key, const std::string& value, const char* doc) {
  out_ << std::string(indent_, ' ') << key << ": " << value;
  if (doc && *doc) out_ << "  # " << doc;
  out_ << "\n";
}

std::string ConfigPrinter::format(double v) { return numberText(v); }

std::string ConfigPrinter::format(const std::string& v) {
  YAML::Emitter e;
  e << YAML::DoubleQuoted << v;
  return e.c_str();
}

std::string ConfigPrinter::format(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + numberText(v[i]);
  return s + "]";
}

std::string ConfigPrinter::format(const Eigen::Isometry3d& T) {
  const Eigen::Matrix4d M = T.matrix().transpose();
  return format(std::vector<double>(M.data(), M.data() + 16));
}

ConfigFile::ConfigFile(YAML::Node root, std::string file)
    : root_(std::move(root)), file_(std::move(file)) {
  if (!root_ || root_.IsNull()) {
    root_ = YAML::Node(YAML::NodeType::Map);
    return;
  }
  if (!root_.IsMap()) throw Error(file_, root_.Mark().line + 1, "expected a map of sections");
  const auto& known = knownSections();
  std::set<std::string> seen;
  for (const auto& item : root_) {
    const std::string key = keyText(item.first, file_, "");
    if (!seen.insert(key).second)
      throw Error(file_, item.first.Mark().line + 1, "duplicate section '" + key + "'");
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      std::string names;
      for (const auto& k : known) names += (names.empty() ? "" : ", ") + k;
      throw Error(file_, item.first.Mark().line + 1,
                  "unknown section '" + key + "' (known: " + names + ")");
    }
  }
}

const std::vector<std::string>& ConfigFile::knownSections() {
  // One per module that has options; each module's parser checks its own keys.
  static const std::vector<std::string> sections = {"sensors", "sim",     "frontend", "ekf",
                                                    "sliding", "eval"};
  return sections;
}

ConfigFile ConfigFile::load(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw Error(path, 0, "config file not found");
  try {
    return ConfigFile(YAML::LoadFile(path), path);
  } catch (const YAML::ParserException& e) {
    throw Error(path, e.mark.line + 1, "YAML syntax error: " + e.msg);
  } catch (const YAML::BadFile&) {
    throw Error(path, 0, "cannot read config file");
  }
}

void ConfigFile::set(const std::string& assignment) {
  const auto fail = [&](const std::string& why) {
    throw Error("--set " + assignment + ": " + why);
  };
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) fail("expected section.key=value");
  const std::string dotted = assignment.substr(0, eq);
  std::vector<std::string> path;
  for (size_t from = 0;;) {
    const size_t dot = dotted.find('.', from);
    path.push_back(dotted.substr(from, dot == std::string::npos ? dot : dot - from));
    if (path.back().empty()) fail("empty key in '" + dotted + "'");
    if (dot == std::string::npos) break;
    from = dot + 1;
  }
  if (path.size() < 2) fail("expected section.key=value, got no key after '" + path[0] + "'");
  const auto& known = knownSections();
  if (std::find(known.begin(), known.end(), path[0]) == known.end()) {
    std::string names;
    for (const auto& k : known) names += (names.empty() ? "" : ", ") + k;
    fail("unknown section '" + path[0] + "' (known: " + names + ")");
  }
  YAML::Node value;
  try {
    value = YAML::Load(assignment.substr(eq + 1));
  } catch (const YAML::ParserException& e) {
    fail("the value is not valid YAML: " + e.msg);
  }
  if (!value || value.IsNull()) fail("no value");
  // Walk down, creating maps that the file does not have; Node::reset rebinds (operator=
  // would overwrite the node it refers to).
  YAML::Node node;
  node.reset(root_);
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    YAML::Node child = node[path[i]];
    if (!child || child.IsNull()) {
      node[path[i]] = YAML::Node(YAML::NodeType::Map);
    } else if (!child.IsMap()) {
      fail("'" + path[i] + "' is not a map of settings");
    }
    YAML::Node next = node[path[i]];
    node.reset(next);
  }
  node[path.back()] = value;
  overrides_.emplace_back(dotted, assignment);
}

void ConfigFile::rethrowForOverride(const Error& e) const {
  for (const auto& [key, assignment] : overrides_) {
    const std::string& r = e.reason();
    if (r.rfind(key + ":", 0) == 0 || r.find("'" + key + "'") != std::string::npos)
      throw Error("--set " + assignment + ": " + r);
  }
}

ConfigFile ConfigFile::fromString(const std::string& yaml, const std::string& name) {
  try {
    return ConfigFile(YAML::Load(yaml), name);
  } catch (const YAML::ParserException& e) {
    throw Error(name, e.mark.line + 1, "YAML syntax error: " + e.msg);
  }
}

}  // namespace sirvio
