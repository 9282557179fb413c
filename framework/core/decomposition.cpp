#include "framework/core/decomposition.hpp"

namespace wb {

const char* StatusName(Status status) {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kNotApplicable:
      return "not_applicable";
    case Status::kFailed:
      return "failed";
  }
  return "failed";
}

}  // namespace wb
