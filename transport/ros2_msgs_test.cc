// The ROS 2 message files (transport/ros2/swarmfuse_msgs/msg) must describe
// the same fields, in the same order and types, as the IDL the nodes use:
// otherwise a ROS 2 node would read the samples wrong.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::string SourceDir() {
  const char* d = std::getenv("SWARMFUSE_SOURCE_DIR");
  return d ? d : ".";
}

std::string Read(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// "type name" per field, in the IDL's spelling of ROS 2 types.
std::vector<std::string> MsgFields(const std::string& name) {
  static const std::map<std::string, std::string> types = {
      {"float32", "float"},      {"float64", "double"},       {"uint8", "uint8"},
      {"int16", "int16"},        {"uint16", "uint16"},        {"uint32", "uint32"},
      {"UwbRange", "UwbRange_"}, {"Detection", "Detection_"}, {"Height", "Height_"}};
  std::vector<std::string> out;
  std::istringstream in(Read(SourceDir() + "/transport/ros2/swarmfuse_msgs/msg/" + name + ".msg"));
  const std::regex field(R"(^\s*([A-Za-z0-9_]+)(\[(\d*)\])?\s+([a-z0-9_]+)\s*(#.*)?$)");
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (line.empty() || line[0] == '#' || !std::regex_match(line, m, field)) continue;
    const std::string t = types.count(m[1]) ? types.at(m[1]) : "?" + m[1].str();
    if (!m[2].matched)
      out.push_back(t + " " + m[4].str());
    else if (m[3].length() == 0)
      out.push_back("sequence<" + t + "> " + m[4].str());
    else
      out.push_back(t + " " + m[4].str() + "[" + m[3].str() + "]");
  }
  return out;
}

std::vector<std::string> IdlFields(const std::string& name) {
  const std::string idl = Read(SourceDir() + "/transport/swarmfuse_msgs.idl");
  const size_t start = idl.find("struct " + name + "_ {");
  EXPECT_NE(start, std::string::npos) << name;
  const size_t end = idl.find("};", start);
  std::istringstream in(idl.substr(start, end - start));
  const std::regex field(R"(^\s*(sequence<\w+>|\w+)\s+(\w+)(\[\d+\])?;.*$)");
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_match(line, m, field)) out.push_back(m[1].str() + " " + m[2].str() + m[3].str());
  }
  return out;
}

TEST(Ros2MsgsTest, MessageFilesMatchTheIdl) {
  for (const char* name : {"UwbRange", "Detection", "Height", "Broadcast"}) {
    const auto idl = IdlFields(name);
    EXPECT_FALSE(idl.empty()) << name;
    EXPECT_EQ(MsgFields(name), idl) << name;
  }
}

}  // namespace
