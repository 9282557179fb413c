#pragma once
/// \file
/// The two error types and the exit codes they map to. InputError is bad input or misuse: it
/// carries every problem found, each with its location, key path and a hint, so users see them
/// all at once. EnvironmentError is a failure of the machine rather than of the input (disk
/// full, permissions, I/O, a damaged or foreign database file, a lock held too long): the same
/// command succeeds once the environment is fixed.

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

/// A failure of the environment: disk full, permissions, I/O, a damaged or foreign database
/// file, a lock held longer than the timeout. what() is "message (hint)".
class EnvironmentError : public std::runtime_error {
 public:
  /// An error with what went wrong and how to fix it (or an empty hint).
  explicit EnvironmentError(const std::string& message, const std::string& hint = {});

  /// What went wrong.
  const std::string& message() const { return message_; }
  /// How to fix it, or empty.
  const std::string& hint() const { return hint_; }

 private:
  std::string message_;
  std::string hint_;
};

/// The error for a file that cannot be created or written: "OPTION: cannot write 'PATH':
/// reason" (the reason from errno when it is set).
[[nodiscard]] EnvironmentError WriteError(const std::string& path, const std::string& option);

/// Exit codes of `bench` (README, Command line).
inline constexpr int kExitOk = 0;           ///< done
inline constexpr int kExitFailed = 1;       ///< ran, but a cell, sample or check failed
inline constexpr int kExitInput = 2;        ///< bad input or usage (InputError)
inline constexpr int kExitEnvironment = 3;  ///< the environment failed or a limit was reached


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
  [[nodiscard]] bool empty() const { return issues_.empty(); }
  /// Throws InputError with everything recorded, if anything.
  void ThrowIfAny() const;
  /// The recorded issues.
  const std::vector<InputIssue>& issues() const { return issues_; }

 private:
  std::vector<InputIssue> issues_;
};

/// Levenshtein distance between `a` and `b` (insertions, deletions, substitutions; bytes).
[[nodiscard]] std::size_t EditDistance(const std::string& a, const std::string& b);

/// The name among `known` nearest to `name` by EditDistance when it is close enough to be a
/// likely typo (distance ≤ max(2, |name|/3), or `name` differs only in case), else "".
[[nodiscard]] std::string NearestName(const std::string& name,
                                      const std::vector<std::string>& known);

/// The hint for an unknown `name`: "did you mean 'X'? known: a, b, …", or "known: a, b, …"
/// when no known name is near; `empty_hint` when `known` is empty.
[[nodiscard]] std::string UnknownNameHint(const std::string& name,
                                          const std::vector<std::string>& known,
                                          const std::string& empty_hint = {});

}  // namespace wb
