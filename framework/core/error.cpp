#include "framework/core/error.hpp"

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

}  // namespace wb
