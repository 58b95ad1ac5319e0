#include "models/config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace murk {
namespace {

struct Inner {
  double gain{1.0};
  std::string mode{"a"};
  template <class V>
  void Visit(V& v) {
    v("gain", gain, Positive());
    v("mode", mode, OneOf({"a", "b"}));
  }
};

enum class Shade { kLight, kDark };

}  // namespace

template <>
struct EnumNames<Shade> {
  static constexpr std::pair<Shade, const char*> kNames[] = {{Shade::kLight, "light"}, {Shade::kDark, "dark"}};
};

namespace {

struct Outer {
  Shade shade{Shade::kLight};
  int count{3};
  bool flag{false};
  Eigen::Vector3d vec{1, 2, 3};
  Inner inner;
  std::vector<Inner> list;
  template <class V>
  void Visit(V& v) {
    v("shade", shade);
    v("count", count, InRange(0, 10));
    v("flag", flag);
    v("vec", vec);
    v("inner", inner);
    v("list", list);
  }
};

ConfigDocument Doc(const std::string& text) {
  ConfigDocument doc;
  doc.root = YAML::Load(text);
  doc.file = "test.yaml";
  return doc;
}

std::string ReadError(ConfigDocument doc) {
  Outer o;
  try {
    ConfigReader::Read(doc, o);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigReader, ReadsValuesAndKeepsDefaults) {
  Outer o;
  ConfigReader::Read(Doc("count: 7\ninner: {gain: 2.5}\nlist: [{mode: b}]\nvec: [4, 5, 6]\n"), o);
  EXPECT_EQ(o.count, 7);
  EXPECT_FALSE(o.flag);
  EXPECT_DOUBLE_EQ(o.inner.gain, 2.5);
  EXPECT_EQ(o.inner.mode, "a");
  ASSERT_EQ(o.list.size(), 1u);
  EXPECT_EQ(o.list[0].mode, "b");
  EXPECT_EQ(o.vec, Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(o.shade, Shade::kLight);
  ConfigReader::Read(Doc("shade: dark\n"), o);
  EXPECT_EQ(o.shade, Shade::kDark);
}

TEST(ConfigReader, ErrorsNameFileLineAndKey) {
  EXPECT_EQ(ReadError(Doc("count: 1\ninner:\n  gian: 2\n")).substr(0, 30),
            "test.yaml:3: inner.gian: unkno");
  EXPECT_EQ(ReadError(Doc("count: x\n")), "test.yaml:1: count: expected an integer, got 'x'");
  EXPECT_EQ(ReadError(Doc("\ncount: 11\n")), "test.yaml:2: count: must be <= 10 and >= 0, got 11");
  EXPECT_EQ(ReadError(Doc("inner: {gain: -1}\n")),
            "test.yaml:1: inner.gain: must be > 0, got -1");
  EXPECT_EQ(ReadError(Doc("inner: {mode: c}\n")),
            "test.yaml:1: inner.mode: invalid choice 'c' (choose one of: a, b)");
  EXPECT_EQ(ReadError(Doc("vec: [1, 2]\n")), "test.yaml:1: vec: expected a list of 3 numbers");
  EXPECT_EQ(ReadError(Doc("flag: maybe\n")), "test.yaml:1: flag: expected true or false, got 'maybe'");
  EXPECT_EQ(ReadError(Doc("list: [{gain: 0}]\n")),
            "test.yaml:1: list[0].gain: must be > 0, got 0");
  EXPECT_EQ(ReadError(Doc("inner: 3\n")), "test.yaml:1: inner: expected a map of keys");
  EXPECT_EQ(ReadError(Doc("shade: grey\n")), "test.yaml:1: shade: invalid choice 'grey' (choose one of: light, dark)");
}

TEST(ConfigOverride, SetsNestedKeysAndIsReportedAsSet) {
  ConfigDocument doc = Doc("count: 1\n");
  ApplyOverride(doc, "inner.gain=4");
  ApplyOverride(doc, "count=2");
  Outer o;
  ConfigReader::Read(doc, o);
  EXPECT_DOUBLE_EQ(o.inner.gain, 4.0);
  EXPECT_EQ(o.count, 2);

  ConfigDocument bad = Doc("count: 1\n");
  ApplyOverride(bad, "inner.gian=4");
  EXPECT_EQ(ReadError(bad).substr(0, 40), "--set inner.gian: inner.gian: unknown ke");
  ConfigDocument typo = Doc("count: 1\n");  // a mistyped section: the --set made it, not the file
  ApplyOverride(typo, "innr.gain=4");
  EXPECT_EQ(ReadError(typo).substr(0, 36), "--set innr.gain: innr: unknown key (");
  EXPECT_THROW(ApplyOverride(bad, "novalue"), ConfigError);
  EXPECT_THROW(ApplyOverride(bad, "count.x=1"), ConfigError);  // count is not a map
}

// A --set-file is a list of --set assignments in a file: applied in order
// with the command line's --set, its keys validated the same way, its
// errors naming its own file and line.
TEST(ConfigOverride, ASetFileAppliesItsKeysInOrderAndNamesItsLines) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "murk_set_file_test";
  std::filesystem::create_directories(dir);
  const std::string good = (dir / "good.yaml").string(), bad = (dir / "bad.yaml").string();
  std::ofstream(good) << "# best.yaml\ninner: {mode: b}\ninner.gain: 4\ncount: 5\n";
  std::ofstream(bad) << "count: 2\ninner.gian: 4\n";
  ConfigDocument doc = Doc("count: 1\n");
  ApplyOverrides(doc, {"@" + good, "count=7"});
  Outer o;
  ConfigReader::Read(doc, o);
  EXPECT_DOUBLE_EQ(o.inner.gain, 4.0);
  EXPECT_EQ(o.inner.mode, "b");
  EXPECT_EQ(o.count, 7);  // the later --set wins
  ConfigDocument d2 = Doc("count: 1\n");
  ApplyOverrides(d2, {"@" + bad});
  EXPECT_EQ(ReadError(d2).rfind(bad + ":2: inner.gian: unknown key", 0), 0u) << ReadError(d2);
  std::ofstream(bad) << "count: 2\ninnr.gain: 4\n";
  ConfigDocument typo = Doc("count: 1\n");
  ApplyOverrides(typo, {"@" + bad});
  EXPECT_EQ(ReadError(typo).rfind(bad + ":2: innr: unknown key", 0), 0u) << ReadError(typo);
  ConfigDocument d3 = Doc("count: 1\n");
  std::ofstream(bad) << "count: 20\n";
  ApplyOverrides(d3, {"@" + bad});
  EXPECT_EQ(ReadError(d3).rfind(bad + ":1: count: ", 0), 0u) << ReadError(d3);  // out of range
  EXPECT_THROW(ApplyOverrides(d3, {"@" + (dir / "nowhere.yaml").string()}), ConfigError);
  std::filesystem::remove_all(dir);
}

TEST(ConfigWriter, RoundTripsThroughTheReader) {
  Outer o;
  o.count = 9;
  o.shade = Shade::kDark;
  o.inner.gain = 0.1;
  o.list.push_back(Inner{3.0, "b"});
  const std::string text = ToYamlText(ConfigWriter::Write(o));
  EXPECT_NE(text.find("gain: 0.1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("shade: dark\n"), std::string::npos) << text;
  Outer back;
  ConfigReader::Read(Doc(text), back);
  EXPECT_EQ(back.count, 9);
  EXPECT_EQ(back.shade, Shade::kDark);
  EXPECT_DOUBLE_EQ(back.inner.gain, 0.1);
  ASSERT_EQ(back.list.size(), 1u);
  EXPECT_EQ(back.list[0].mode, "b");
}

TEST(ConfigDocument, MissingAndBrokenFiles) {
  try {
    LoadConfigDocument("/nonexistent/x.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/x.yaml: cannot open the file");
  }
  const auto path = std::filesystem::temp_directory_path() / "murk_broken.yaml";
  std::ofstream(path) << "a: 1\nb: [1, 2\n";
  try {
    LoadConfigDocument(path.string());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("murk_broken.yaml:"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos);
  }
}

}  // namespace
}  // namespace murk
