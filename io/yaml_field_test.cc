#include "io/yaml_field.h"

#include <gtest/gtest.h>

#include <string>

namespace swarmfuse::io {
namespace {

std::string ErrorOf(const std::string& text, const std::function<void(const YamlField&)>& read) {
  try {
    read(YamlDocument::Parse(text, "f.yaml").root());
  } catch (const YamlError& e) {
    return e.what();
  }
  return "";
}

TEST(YamlFieldTest, ReadsTypedFieldsAndLeavesAbsentOnesAlone) {
  const YamlDocument doc = YamlDocument::Parse(
      "a: 1.5\nb: -3\nc: true\nd: text\ne: [1, 2, 3]\nnested:\n  x: 2\nempty:\n", "f.yaml");
  const YamlField root = doc.root();
  EXPECT_TRUE(root.ExpectMap({"a", "b", "c", "d", "e", "nested", "empty"}));
  double a = 0, absent = 7;
  int b = 0;
  bool c = false;
  std::string d;
  Eigen::Vector3d e;
  EXPECT_TRUE(root.Get("a", &a) && root.Get("b", &b) && root.Get("c", &c) && root.Get("d", &d) &&
              root.Get("e", &e) && root.Get("zzz", &absent));
  EXPECT_EQ(a, 1.5);
  EXPECT_EQ(b, -3);
  EXPECT_TRUE(c);
  EXPECT_EQ(d, "text");
  EXPECT_EQ(e, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(absent, 7);
  EXPECT_EQ(root["nested"]["x"].Int(), 2);
  EXPECT_EQ(root["nested"]["x"].path(), "nested.x");
  EXPECT_TRUE(root["empty"].ExpectMap({"q"})) << "a key with nothing after it: an empty section";
  EXPECT_TRUE(root["missing"]["deeper"].ExpectMap({})) << "an absent section";
}

TEST(YamlFieldTest, ErrorsNameFileLineColumnAndField) {
  EXPECT_EQ(ErrorOf("a:\n  b: x\n",
                    [](const YamlField& f) {
                      double v;
                      f["a"].Get("b", &v);
                    }),
            "f.yaml:2:6: field 'a.b': expected a finite number, got 'x'");
  EXPECT_EQ(ErrorOf("a: .nan\n", [](const YamlField& f) { f["a"].Double(); }),
            "f.yaml:1:4: field 'a': expected a finite number, got '.nan'");
  EXPECT_EQ(ErrorOf("a: 1\nb: 2\n", [](const YamlField& f) { f.ExpectMap({"a"}); }),
            "f.yaml:2:1: field 'b': unknown field (known: a)");
  EXPECT_EQ(ErrorOf("a: 1\na: 2\n", [](const YamlField& f) { f.ExpectMap({"a"}); }),
            "f.yaml:2:1: field 'a': key given twice");
  EXPECT_EQ(ErrorOf("a: [1, 2]\n", [](const YamlField& f) { f["a"].Vec3(); }),
            "f.yaml:1:4: field 'a': expected a list of 3 numbers [x, y, z]");
  EXPECT_EQ(ErrorOf("a: {b: 1}\n", [](const YamlField& f) { f["a"]["c"].Fail("needed"); }),
            "f.yaml:1:4: field 'a.c': needed")
      << "an absent field is located at its parent";
  EXPECT_NE(ErrorOf("a: [1, 2\n", [](const YamlField&) {}).find("f.yaml:"), std::string::npos);
  EXPECT_EQ(ErrorOf("a:\n", [](const YamlField& f) { f["a"].Double(); }),
            "f.yaml:1:1: field 'a': expected a finite number, got 'nothing'")
      << "given empty: no number, located at its key";
  EXPECT_NE(ErrorOf("a: 2.5\n", [](const YamlField& f) { f["a"].Int(); }).find("integer"),
            std::string::npos);
  EXPECT_NE(ErrorOf("a: maybe\n", [](const YamlField& f) { f["a"].Bool(); }).find("true or false"),
            std::string::npos);
}

TEST(YamlFieldTest, ACollectingReportListsEveryProblemAndCarriesOn) {
  IssueSink sink = IssueSink::Collecting(10);
  const YamlDocument doc =
      YamlDocument::Parse("a: x\nb: y\nc: 1\nc: 2\nnew: 1\n", YamlReport::ToSink("m.yaml", sink));
  const YamlField root = doc.root();
  EXPECT_FALSE(root.ExpectMap({"a", "b", "c"}, /*unknown_is_error=*/false));
  double v = 0;
  EXPECT_FALSE(root.Get("a", &v));
  EXPECT_FALSE(root.Get("b", &v));
  ASSERT_EQ(sink.errors().size(), 3u);
  EXPECT_EQ(sink.errors()[0].line, 4);
  EXPECT_EQ(sink.errors()[0].column, "c");
  EXPECT_EQ(sink.errors()[0].message, "key given twice");
  EXPECT_EQ(sink.errors()[2].column, "b");
  ASSERT_EQ(sink.warnings().size(), 1u);
  EXPECT_EQ(sink.warnings()[0].column, "new");
}

}  // namespace
}  // namespace swarmfuse::io
