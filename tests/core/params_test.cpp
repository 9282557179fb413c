#include "framework/params.hpp"

#include <gtest/gtest.h>

namespace wb {
namespace {

struct Example {
  double w = 0.5;
  int s = 0;
  bool flag = false;
  std::string backend = "ipm";
  std::vector<double> list;
  void Visit(ParamVisitor& v) {
    v.Real("w", &w, "weight", "", 0.0, 0.999);
    v.Integer("s", &s, "selector", 0, 1);
    v.Flag("flag", &flag, "a flag");
    v.Choice("backend", &backend, "solver", "ipm|ipopt");
    v.RealList("list", &list, "values", "kg");
  }
};

ParamValues FromCommandLine(std::initializer_list<std::string> items) {
  ParamValues out;
  for (const auto& item : items) {
    const auto [k, v] = SplitAssignment(item);
    out[k] = ParseCommandLineValue(v);
  }
  return out;
}

TEST(ParamsTest, BindsValues) {
  Example e;
  IssueCollector issues;
  ApplyParamValues(FromCommandLine({"w=0.25", "s=1", "flag=true", "backend=ipopt", "list=[1,2.5]"}),
                   "", &issues, [&](ParamVisitor& v) { e.Visit(v); });
  EXPECT_TRUE(issues.empty());
  EXPECT_DOUBLE_EQ(e.w, 0.25);
  EXPECT_EQ(e.s, 1);
  EXPECT_TRUE(e.flag);
  EXPECT_EQ(e.backend, "ipopt");
  EXPECT_EQ(e.list, (std::vector<double>{1, 2.5}));
}

TEST(ParamsTest, ReportsEveryProblemAtOnce) {
  Example e;
  IssueCollector issues;
  ApplyParamValues(FromCommandLine({"w=2", "s=x", "backend=cvx", "typo=1"}), "methods[0].", &issues,
                   [&](ParamVisitor& v) { e.Visit(v); });
  ASSERT_EQ(issues.issues().size(), 4u);
  std::string all;
  for (const auto& i : issues.issues()) all += i.ToString() + "\n";
  EXPECT_NE(all.find("methods[0].w: value 2 is outside [0, 0.999]"), std::string::npos) << all;
  EXPECT_NE(all.find("methods[0].s: expected an integer"), std::string::npos) << all;
  EXPECT_NE(all.find("'cvx' is not one of ipm|ipopt"), std::string::npos) << all;
  EXPECT_NE(all.find("methods[0].typo: unknown parameter"), std::string::npos) << all;
  EXPECT_DOUBLE_EQ(e.w, 0.5);  // untouched on error
}

TEST(ParamsTest, DescribesDefaults) {
  Example e;
  const auto docs = DescribeParams([&](ParamVisitor& v) { e.Visit(v); });
  ASSERT_EQ(docs.size(), 5u);
  EXPECT_EQ(docs[0].name, "w");
  EXPECT_EQ(docs[0].default_value, "0.5");
  EXPECT_EQ(docs[3].range, "ipm|ipopt");
  EXPECT_EQ(docs[4].unit, "kg");
}

struct WithCommand {
  std::vector<std::string> command;
  void Visit(ParamVisitor& v) { v.StringList("command", &command, "program and arguments"); }
};

// A string list from the command line: split at spaces, or a list of quoted strings that keeps
// spaces and escapes; formatted back as such a list (what the database and cell keys hold).
TEST(ParamsTest, StringLists) {
  const auto bind = [](const std::string& assignment, IssueCollector* issues) {
    WithCommand c;
    ApplyParamValues(FromCommandLine({assignment}), "--param ", issues,
                     [&](ParamVisitor& v) { c.Visit(v); });
    return c.command;
  };
  IssueCollector issues;
  EXPECT_EQ(bind("command=python3  my_method.py -v", &issues),
            (std::vector<std::string>{"python3", "my_method.py", "-v"}));
  EXPECT_EQ(bind(R"(command=["python3", "my method.py", "a\"b"])", &issues),
            (std::vector<std::string>{"python3", "my method.py", "a\"b"}));
  EXPECT_EQ(bind("command=[]", &issues), std::vector<std::string>{});
  EXPECT_TRUE(issues.empty());
  bind("command=3", &issues);
  ASSERT_EQ(issues.issues().size(), 1u);
  EXPECT_NE(issues.issues()[0].ToString().find("--param command: expected a list of strings"),
            std::string::npos)
      << issues.issues()[0].ToString();
  EXPECT_EQ(FormatParamValue(std::vector<std::string>{"python3", "my method.py", "a\"b"}),
            R"(["python3", "my method.py", "a\"b"])");
  WithCommand c;
  c.command = {"sh", "x.sh"};
  const auto docs = DescribeParams([&](ParamVisitor& v) { c.Visit(v); });
  ASSERT_EQ(docs.size(), 1u);
  EXPECT_EQ(docs[0].type, "string list");
  EXPECT_EQ(docs[0].default_value, R"(["sh", "x.sh"])");
}

TEST(ParamsTest, RejectsAssignmentWithoutEquals) {
  EXPECT_THROW(SplitAssignment("w0.5"), InputError);
}

}  // namespace
}  // namespace wb
