/// \file
/// Ipopt-based solves from several threads at once, as `bench run --jobs N` and `bench analyze
/// --jobs N` run cells: Debian's Ipopt 3.11 drives MUMPS, which is not thread-safe, so the
/// methods serialise their Ipopt calls (methods/ipopt_lock.hpp). Each thread must get exactly
/// the answers a lone thread gets.

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "framework/catalog.hpp"
#include "framework/params.hpp"
#include "tests/support/canonical_problems.hpp"

namespace wb {
namespace {

struct Answer {
  Status status = Status::kFailed;
  Wrenches h_M;
};

// Each method under test, with the parameters that make it call Ipopt on every sample.
std::unique_ptr<Method> Create(const std::string& id) {
  ParamValues values;
  if (id == "opt") values["backend"] = ParseCommandLineValue("ipopt");
  if (id == "schmidts") {  // one start of at most 60 iterations: each sample stays short
    values["starts"] = ParseCommandLineValue("1");
    values["max_iterations"] = ParseCommandLineValue("60");
  }
  return CreateMethod(BuiltinMethods(), id, values);
}

std::vector<Answer> Solve(const std::string& id, const std::vector<Problem>& problems) {
  auto method = Create(id);
  std::vector<Answer> answers(problems.size());
  for (std::size_t k = 0; k < problems.size(); ++k) {
    Decomposition d;
    answers[k].status = method->Decompose(problems[k], &d);
    answers[k].h_M = d.h_M;
  }
  return answers;
}

TEST(IpoptThreads, ConcurrentSolvesGiveTheAnswersOfALoneThread) {
  for (const auto& entry : BuiltinMethods()) {
    if ((entry.info.id == "opt" || entry.info.id == "schmidts") && !entry.available) {
      GTEST_SKIP() << entry.info.id << " was built without Ipopt";
    }
  }
  // Fixed seed (printed on failure through the problem index): n = 3..6, random wrenches.
  std::mt19937_64 rng(20261218);
  std::vector<Problem> problems;
  problems.reserve(8);
  for (int k = 0; k < 8; ++k) problems.push_back(testing::RandomProblem(rng, 3 + k % 4));
  for (const std::string id : {"opt", "schmidts"}) {
    const std::vector<Answer> alone = Solve(id, problems);
    // Four threads (more than the cores, so that solves overlap), two methods each.
    std::vector<std::vector<Answer>> got(4);
    std::vector<std::thread> threads;
    for (std::size_t t = 0; t < got.size(); ++t) {
      threads.emplace_back([&, t] { got[t] = Solve(t % 2 == 0 ? id : "opt", problems); });
    }
    for (auto& thread : threads) thread.join();
    const std::vector<Answer> opt_alone = id == "opt" ? alone : Solve("opt", problems);
    for (std::size_t t = 0; t < got.size(); ++t) {
      const std::vector<Answer>& want = t % 2 == 0 ? alone : opt_alone;
      for (std::size_t k = 0; k < problems.size(); ++k) {
        ASSERT_EQ(got[t][k].status, want[k].status) << id << " thread " << t << " problem " << k;
        // Bit for bit: the same solver on the same input in the same process.
        EXPECT_TRUE(got[t][k].h_M == want[k].h_M) << id << " thread " << t << " problem " << k;
      }
    }
  }
}

}  // namespace
}  // namespace wb
