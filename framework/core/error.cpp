#include "framework/core/error.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <sstream>

namespace wb {

std::string InputIssue::ToString() const {
  std::ostringstream out;
  if (!file.empty()) {
    out << file;
    if (line > 0) out << ':' << line;
    if (column > 0) out << ':' << column;
    out << ": ";
  } else if (line > 0) {
    out << "line " << line << ": ";
  }
  if (!key_path.empty()) out << key_path << ": ";
  out << message;
  if (!hint.empty()) out << " (" << hint << ')';
  return out.str();
}

InputError::InputError(InputIssue issue) : InputError(std::vector<InputIssue>{std::move(issue)}) {}

InputError::InputError(std::vector<InputIssue> issues)
    : std::runtime_error(Join(issues)), issues_(std::move(issues)) {}

InputError::InputError(const std::string& message, const std::string& key_path,
                       const std::string& hint)
    : InputError(InputIssue{{}, 0, 0, key_path, message, hint}) {}

std::string InputError::Join(const std::vector<InputIssue>& issues) {
  std::string all;
  for (const auto& issue : issues) {
    if (!all.empty()) all += '\n';
    all += issue.ToString();
  }
  return all;
}

EnvironmentError::EnvironmentError(const std::string& message, const std::string& hint)
    : std::runtime_error(hint.empty() ? message : message + " (" + hint + ")"),
      message_(message),
      hint_(hint) {}

EnvironmentError WriteError(const std::string& path, const std::string& option) {
  const int error = errno;
  std::string message = (option.empty() ? "" : option + ": ") + "cannot write '" + path + "'";
  if (error != 0) message += std::string(": ") + std::strerror(error);
  return EnvironmentError(message, "check the directory's permissions and free space");
}

void IssueCollector::Add(const std::string& key_path, const std::string& message,
                         const std::string& hint) {
  issues_.push_back(InputIssue{{}, 0, 0, key_path, message, hint});
}

void IssueCollector::Add(const InputError& error) {
  for (const auto& issue : error.issues()) issues_.push_back(issue);
}

void IssueCollector::ThrowIfAny() const {
  if (!issues_.empty()) throw InputError(issues_);
}

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

std::string NearestName(const std::string& name, const std::vector<std::string>& known) {
  auto lower = [](std::string s) {
    for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  const std::size_t limit = std::max<std::size_t>(2, name.size() / 3);
  std::string best;
  std::size_t best_distance = limit + 1;
  for (const auto& k : known) {
    const std::size_t d = lower(k) == lower(name) ? 0 : EditDistance(name, k);
    if (d < best_distance) {
      best_distance = d;
      best = k;
    }
  }
  return best;
}

std::string UnknownNameHint(const std::string& name, const std::vector<std::string>& known,
                            const std::string& empty_hint) {
  if (known.empty()) return empty_hint;
  std::string list;
  for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
  const std::string nearest = NearestName(name, known);
  return (nearest.empty() ? "" : "did you mean '" + nearest + "'? ") + "known: " + list;
}

}  // namespace wb
