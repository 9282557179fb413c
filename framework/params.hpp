#pragma once
/// \file
/// Plain-struct parameters with one visitor (ARCHITECTURE.md "Plug-ins"): a parameter struct
/// lists each field once in `Visit(ParamVisitor&)`; the same list reads values strictly (CLI
/// `k=v`, TOML), writes the effective values, and documents them for `bench list --verbose`.

#include <functional>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "framework/core/error.hpp"

namespace wb {

/// A parameter value as read from the user, before it is bound to a field.
using ParamValue = std::variant<bool, long long, double, std::string, std::vector<double>,
                                std::vector<std::string>>;

/// A value with where it came from, for error messages.
struct SourcedValue {
  ParamValue value;
  std::string file;  ///< empty for command-line values
  int line = 0;
  int column = 0;
};

/// Parameter values keyed by field name.
using ParamValues = std::map<std::string, SourcedValue>;

/// Visitor over the fields of a parameter struct. Each call names one field with its doc string.
class ParamVisitor {
 public:
  virtual ~ParamVisitor() = default;
  /// A real-valued field with its unit ("" for dimensionless) and inclusive bounds.
  virtual void Real(const char* name, double* value, const char* doc, const char* unit, double min,
                    double max) = 0;
  /// An integer field with inclusive bounds.
  virtual void Integer(const char* name, int* value, const char* doc, int min, int max) = 0;
  /// A boolean field.
  virtual void Flag(const char* name, bool* value, const char* doc) = 0;
  /// A string field restricted to `choices` ("a|b|c"; empty = free text).
  virtual void Choice(const char* name, std::string* value, const char* doc,
                      const char* choices) = 0;
  /// A list of reals (e.g. per-effector values); empty means "default".
  virtual void RealList(const char* name, std::vector<double>* value, const char* doc,
                        const char* unit) = 0;
  /// A list of strings (e.g. a command and its arguments). A single string given for it is split
  /// at spaces.
  virtual void StringList(const char* name, std::vector<std::string>* value, const char* doc) = 0;
};

/// Documentation of one parameter, as `bench list methods --verbose` prints it.
struct ParamDoc {
  std::string name;
  std::string type;           ///< "real", "integer", "bool", "choice", "real list", "string list"
  std::string default_value;  ///< formatted default
  std::string doc;
  std::string unit;
  std::string range;  ///< "[0, 1)", "ipm|ipopt", …
};

/// Parses a command-line `key=value` into a value (number, bool, list "[1,2]" or "1,2", list of
/// double-quoted strings `["a", "b c"]`, string).
SourcedValue ParseCommandLineValue(const std::string& text);

/// Splits "key=value"; throws InputError when there is no '='.
std::pair<std::string, std::string> SplitAssignment(const std::string& text);

/// Formats a value for messages and the database ("0.5", "true", "[1, 2]", "ipm", a string list
/// as `["python3", "a b.py"]` with `"` and `\` escaped).
std::string FormatParamValue(const ParamValue& value);

/// Binds `values` onto the fields of `params` (anything with `Visit(ParamVisitor&)`).
/// Unknown keys, wrong types and out-of-range values are collected into `issues`, each with
/// `key_prefix + name` as key path.
void ApplyParamValues(const ParamValues& values, const std::string& key_prefix,
                      IssueCollector* issues, const std::function<void(ParamVisitor&)>& visit);

/// Lists each field with its type, default (the value currently in the struct) and doc.
std::vector<ParamDoc> DescribeParams(const std::function<void(ParamVisitor&)>& visit);

/// The effective value of each field, formatted, keyed by name (for the database and hashes).
std::map<std::string, std::string> EffectiveParams(const std::function<void(ParamVisitor&)>& visit);

}  // namespace wb
