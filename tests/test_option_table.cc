// util/option_table.h: typed declarations, their checks and composition, and
// the pipelines' tables (every keyword declared once, every default valid).
#include <gtest/gtest.h>

#include <string>

#include "pipelines/option_tables.h"
#include "util/option_table.h"

namespace sceneglue {
namespace {

struct Inner {
  double shift = 3.0;
};
struct Outer {
  int count = 10;
  size_t budget = 1024;
  bool fast = true;
  std::string mode = "a";
  Inner inner;
};

OptionTable<Inner> InnerTable() {
  OptionTable<Inner> t;
  t.Add("shift", &Inner::shift, "shift").Range(0, 5);
  return t;
}

OptionTable<Outer> OuterTable() {
  OptionTable<Outer> t;
  t.Add("count", &Outer::count, "count").Range(1, 100);
  t.Add("budget", &Outer::budget, "budget");
  t.Add("fast", &Outer::fast, "fast").Negatable();
  t.Add("mode", &Outer::mode, "mode").Choices({"a", "b"});
  t.Include(InnerTable(), [](Outer& o) -> Inner& { return o.inner; });
  t.AddView(
      "slow", OptionType::kBool, [](const Outer& o) -> OptionValue { return !o.fast; },
      [](Outer& o, const OptionValue& v) { o.fast = !std::get<bool>(v); }, "slow");
  return t;
}

TEST(OptionTable, ValuesAreCheckedAndStoredWhereDeclared) {
  const OptionTable<Outer> table = OuterTable();
  Outer o;
  table.FindKeyword("count")->Set(o, int64_t{42});
  table.FindKeyword("shift")->Set(o, int64_t{2});  // an integer is a number
  table.FindKeyword("mode")->Set(o, std::string("b"));
  table.FindKeyword("slow")->Set(o, true);
  EXPECT_EQ(o.count, 42);
  EXPECT_DOUBLE_EQ(o.inner.shift, 2.0);
  EXPECT_EQ(o.mode, "b");
  EXPECT_FALSE(o.fast);
  EXPECT_EQ(std::get<bool>(table.FindKeyword("slow")->get(o)), true);
  EXPECT_EQ(table.FindKeyword("budget")->flag, "--budget");
}

TEST(OptionTable, RefusalsNameTheFlagTheBoundAndTheValue) {
  const OptionTable<Outer> table = OuterTable();
  Outer o;
  const auto message = [&](const char* keyword, const OptionValue& v) {
    try {
      table.FindKeyword(keyword)->Set(o, v);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message("count", int64_t{0}), "--count (count): expected an integer in [1, 100], got 0");
  EXPECT_EQ(message("budget", int64_t{-1}).rfind("--budget (budget): expected an integer in [0, ", 0), 0u);
  EXPECT_EQ(message("shift", 5.5), "--shift (shift): expected a number in [0, 5], got 5.5");
  EXPECT_EQ(message("mode", std::string("c")), "--mode (mode): expected one of a | b, got c");
  EXPECT_EQ(message("fast", int64_t{1}), "--fast (fast): expected true or false, got 1");
  EXPECT_EQ(message("count", std::string("7")), "--count (count): expected an integer, got 7");
  EXPECT_EQ(o.count, 10);  // nothing stored by a refusal
  EXPECT_EQ(o.mode, "a");
}

TEST(OptionTable, AKeywordIsDeclaredOnce) {
  OptionTable<Outer> table = OuterTable();
  EXPECT_THROW(table.Add("count", &Outer::count, "again"), Error);
  EXPECT_THROW(table.Include(InnerTable(), [](Outer& o) -> Inner& { return o.inner; }), Error);
  EXPECT_THROW(table.Find("absent"), Error);
}

TEST(OptionTable, TheConfigurationLineNamesWhatDiffersFromTheDefaults) {
  const OptionTable<Outer> table = OuterTable();
  Outer o;
  EXPECT_EQ(NonDefaultFlags(o, table), "");
  o.count = 7;
  o.fast = false;
  o.inner.shift = 0.5;
  // fast off is both --no-fast and --slow: each declaration says it its own way.
  EXPECT_EQ(NonDefaultFlags(o, table), "--count 7 --no-fast --shift 0.5 --slow");
  SfmOptions sfm;
  sfm.match.matcher = MatcherKind::kNearestNeighbor;
  sfm.refine = false;
  sfm.images = "my images";
  EXPECT_EQ(NonDefaultFlags(sfm, SfmOptionTable()), "--images 'my images' --matcher nn --no-refine");
}

TEST(OptionTable, NumbersReadBackFromTheirText) {
  EXPECT_EQ(OptionValueText(0.02), "0.02");
  EXPECT_EQ(OptionValueText(0.7), "0.7");
  EXPECT_EQ(OptionValueText(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(OptionValueText(int64_t{16000}), "16000");
  EXPECT_EQ(OptionValueText(true), "on");
}

// Every default of every pipeline table passes its own declaration's check:
// the struct's initialiser and the declared bounds and choices agree (the
// ones left unset by default aside).
template <typename Options>
void ExpectDefaultsPass(const OptionTable<Options>& table, const std::string& name) {
  const Options defaults;
  for (const auto& d : table.declarations()) {
    const OptionValue value = d.get(defaults);
    // Required ones have no default; an empty text means "unset" (the pipeline decides).
    if (d.required || OptionValueText(value).empty()) continue;
    Options o;
    EXPECT_NO_THROW(d.Set(o, value)) << name << " " << d.flag;
    EXPECT_FALSE(d.help.empty()) << name << " " << d.flag;
  }
}

TEST(OptionTable, ThePipelineTablesAcceptTheirOwnDefaults) {
  ExpectDefaultsPass(ExtractOptionTable(), "extract");
  ExpectDefaultsPass(MatchOptionTable(), "match");
  ExpectDefaultsPass(PairsOptionTable(), "pairs");
  ExpectDefaultsPass(MergeOptionTable(), "merge");
  ExpectDefaultsPass(RefineOptionTable(), "refine");
  ExpectDefaultsPass(ImportOptionTable(), "import");
  ExpectDefaultsPass(TriangulateOptionTable(), "triangulate");
  ExpectDefaultsPass(LocalizeOptionTable(), "localize");
  ExpectDefaultsPass(ColmapMatchOptionTable(), "colmap-match");
  ExpectDefaultsPass(ReportOptionTable(), "report");
  ExpectDefaultsPass(SfmOptionTable(), "sfm");
}

}  // namespace
}  // namespace sceneglue
