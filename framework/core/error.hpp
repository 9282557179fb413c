#pragma once
/// \file
/// The one error type for bad input and misuse: it carries every
/// problem found, each with its location, key path and a hint, so users see them all at once.

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace wb {

/// One problem with user input.
struct InputIssue {
  std::string file;      ///< source file, or empty
  int line = 0;          ///< 1-based line, 0 when unknown
  int column = 0;        ///< 1-based column, 0 when unknown
  std::string key_path;  ///< e.g. "methods[2].params.w", or empty
  std::string message;   ///< what is wrong
  std::string hint;      ///< how to fix it, or empty

  /// "file:line:col: key: message (hint)".
  std::string ToString() const;
};

/// Bad input or misuse; holds one or more issues.
class InputError : public std::runtime_error {
 public:
  /// An error with a single issue.
  explicit InputError(InputIssue issue);
  /// An error with several issues (must not be empty).
  explicit InputError(std::vector<InputIssue> issues);
  /// Convenience: an issue with only a message and optional key path and hint.
  explicit InputError(const std::string& message, const std::string& key_path = {},
                      const std::string& hint = {});

  /// All issues, in the order found.
  const std::vector<InputIssue>& issues() const { return issues_; }

 private:
  static std::string Join(const std::vector<InputIssue>& issues);
  std::vector<InputIssue> issues_;
};

/// A resource limit was reached (a time limit such as `bench query --timeout`): not bad input,
/// so the command line reports it with its own exit code (3, as for running out of memory).
class LimitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Collects issues and throws them together.
class IssueCollector {
 public:
  /// Records one issue.
  void Add(InputIssue issue) { issues_.push_back(std::move(issue)); }
  /// Records a message-only issue.
  void Add(const std::string& key_path, const std::string& message, const std::string& hint = {});
  /// Adds all issues of an error.
  void Add(const InputError& error);
  /// True when nothing was recorded.
  bool empty() const { return issues_.empty(); }
  /// Throws InputError with everything recorded, if anything.
  void ThrowIfAny() const;
  /// The recorded issues.
  const std::vector<InputIssue>& issues() const { return issues_; }

 private:
  std::vector<InputIssue> issues_;
};

/// Levenshtein distance between `a` and `b` (insertions, deletions, substitutions; bytes).
std::size_t EditDistance(const std::string& a, const std::string& b);

/// The name among `known` nearest to `name` by EditDistance when it is close enough to be a
/// likely typo (distance ≤ max(2, |name|/3), or `name` differs only in case), else "".
std::string NearestName(const std::string& name, const std::vector<std::string>& known);

/// The hint for an unknown `name`: "did you mean 'X'? known: a, b, …", or "known: a, b, …"
/// when no known name is near; `empty_hint` when `known` is empty.
std::string UnknownNameHint(const std::string& name, const std::vector<std::string>& known,
                            const std::string& empty_hint = {});

}  // namespace wb
