// `lightcast vertex-colors`, run as a user runs it: exit codes, stderr, and no partial output.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "api/requests.h"

namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code;
  std::string err;
};

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("lightcast-cli-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }

  CliRun run(const std::string& args) {
    const fs::path err = dir_ / "stderr.txt";
    const std::string cmd = std::string(LIGHTCAST_CLI) + " " + args + " 2>" + err.string();
    const int status = std::system(cmd.c_str());
    std::ifstream in(err);
    std::stringstream ss;
    ss << in.rdbuf();
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
  }

  static std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  fs::path dir_;
};

const char* kTriangle = R"({
  "camera": {"view_matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]},
  "lights": [{}],
  "objects": [{"name": "t", "mesh": {"positions": [0,0,0, 1,0,0, 0,1,0], "indices": [0,1,2],
                                      "normals": [0,0,1, 0,0,1, 0,0,1]}}]
})";

TEST_F(Cli, WritesTheAnswer) {
  const fs::path scene = write("scene.json", kTriangle);
  const fs::path out = dir_ / "out.json";
  const CliRun r = run("vertex-colors " + scene.string() + " -o " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto answer = nlohmann::json::parse(slurp(out));
  ASSERT_EQ(answer["objects"].size(), 1u);
  const auto& o = answer["objects"][0];
  EXPECT_EQ(o["name"], "t");
  EXPECT_EQ(o["vertex_count"], 3);
  ASSERT_EQ(o["colors"].size(), 12u);
  EXPECT_NEAR(o["colors"][0].get<double>(), 0.84, 1e-6);  // GL defaults: 0.2*0.2 + 0.8
  EXPECT_FALSE(o.contains("back_colors"));
  EXPECT_FALSE(o.contains("positions"));  // given normals: the vertex set is the input's
}

TEST_F(Cli, Base64Encoding) {
  std::string text = kTriangle;
  text.insert(1, R"("vertex_output": {"encoding": "base64-f32"},)");
  const fs::path scene = write("scene.json", text);
  const fs::path out = dir_ / "out.json";
  ASSERT_EQ(run("vertex-colors " + scene.string() + " -o " + out.string()).exit_code, 0);
  const auto answer = nlohmann::json::parse(slurp(out));
  // 12 floats = 48 bytes = 64 base64 characters.
  ASSERT_TRUE(answer["objects"][0]["colors"].is_string());
  EXPECT_EQ(answer["objects"][0]["colors"].get<std::string>().size(), 64u);
}

TEST_F(Cli, BadSceneExitsNonZeroWithThePathAndWritesNothing) {
  std::string text = kTriangle;
  text.replace(text.find("[{}]"), 4, R"([{"spot_cutoff": 95}])");
  const fs::path scene = write("scene.json", text);
  const fs::path out = dir_ / "out.json";
  const CliRun r = run("vertex-colors " + scene.string() + " -o " + out.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("/lights/0/spot_cutoff"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& entry : fs::directory_iterator(dir_))  // no temporary left behind either
    EXPECT_EQ(entry.path().filename().string().find("out.json"), std::string::npos);
}

TEST_F(Cli, RequestMemoryBudgetIsTheServersAndCanBeRaised) {
  // The plane of issue 11, 3200x3200 quads, faceted: several GiB; refused by default
  // (the server's 1.5 GiB) with the field that makes it big, and nothing written.
  const fs::path scene =
      write("plane.json",
            R"({"lights":[{}],"objects":[{"primitive":{"type":"plane","resolution":[3200,3200]},)"
            R"("normals":{"mode":"faceted"}}]})");
  const fs::path out = dir_ / "out.json";
  CliRun r = run("vertex-colors " + scene.string() + " -o " + out.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("too_large"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/objects/0/"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // A sphere of 256x128 (33k vertices, some MiB) under a budget of 1 MiB is refused too; with
  // the default it is lit.
  const fs::path small = write(
      "sphere.json",
      R"({"lights":[{}],"objects":[{"primitive":{"type":"sphere","segments":256,"rings":128}}]})");
  r = run("vertex-colors " + small.string() + " -o " + out.string() + " --max-request-memory 1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("too_large"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  r = run("vertex-colors " + small.string() + " -o " + out.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = run("vertex-colors " + small.string() + " --max-request-memory 0");
  EXPECT_EQ(r.exit_code, 2);
}

TEST_F(Cli, MalformedJsonExitsNonZero) {
  const fs::path scene = write("scene.json", "{\"objects\": [");
  const fs::path out = dir_ / "out.json";
  const CliRun r = run("vertex-colors " + scene.string() + " -o " + out.string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("malformed_json"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(Cli, MissingFileAndUsage) {
  EXPECT_EQ(run("vertex-colors " + (dir_ / "nope.json").string()).exit_code, 1);
  EXPECT_EQ(run("").exit_code, 2);
  EXPECT_EQ(run("frobnicate x").exit_code, 2);
  EXPECT_EQ(run("--help").exit_code, 0);
}

TEST_F(Cli, RenderWritesAnImageInTheExtensionsFormat) {
  const fs::path scene = write("scene.json", kTriangle);
  for (const char* name : {"out.png", "out.jpg", "out.tif", "out.exr", "out.webp"}) {
    const fs::path out = dir_ / name;
    const CliRun r = run("render " + scene.string() + " -o " + out.string());
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
    const std::string bytes = slurp(out);
    ASSERT_GT(bytes.size(), 8u);
    const std::string ext = out.extension().string();
    if (ext == ".png") EXPECT_EQ(bytes.substr(1, 3), "PNG");
    if (ext == ".jpg") EXPECT_EQ(static_cast<unsigned char>(bytes[0]), 0xFF);
    if (ext == ".tif") EXPECT_TRUE(bytes.substr(0, 2) == "II" || bytes.substr(0, 2) == "MM");
    if (ext == ".exr") EXPECT_EQ(static_cast<unsigned char>(bytes[0]), 0x76);  // OpenEXR magic
    if (ext == ".webp") EXPECT_EQ(bytes.substr(8, 4), "WEBP");
  }
}

TEST_F(Cli, RenderRefusesBadImageSettingsAndWritesNothing) {
  const struct {
    const char* image;
    const char* path;
  } cases[] = {
      {R"("image": {"width": 0})", "/image/width"},
      {R"("image": {"samples": 65})", "/image/samples"},
      {R"("image": {"width": 10, "height": 10, "region": [0, 0, 11, 5]})", "/image/region"},
      {R"("output": {"format": "jpeg", "bit_depth": 16})", "/output/bit_depth"},
      {R"("output": {"format": "bmp"})", "/output/format"},
  };
  for (const auto& c : cases) {
    std::string text = kTriangle;
    text.insert(1, std::string(c.image) + ",");
    const fs::path scene = write("scene.json", text);
    const fs::path out = dir_ / "out.png";
    const CliRun r = run("render " + scene.string() + " -o " + out.string());
    EXPECT_EQ(r.exit_code, 1) << c.image;
    EXPECT_NE(r.err.find(c.path), std::string::npos) << c.image << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.image;
  }
}

TEST_F(Cli, RenderBytesDoNotDependOnThreads) {
  const fs::path scene = fs::path(LIGHTCAST_SOURCE_DIR) / "examples" / "shading-modes.json";
  std::string first;
  for (const char* threads : {"1", "2", "4"}) {
    const fs::path out = dir_ / (std::string("t") + threads + ".png");
    ASSERT_EQ(
        run("render " + scene.string() + " -o " + out.string() + " --threads " + threads).exit_code,
        0);
    const std::string bytes = slurp(out);
    if (first.empty()) first = bytes;
    EXPECT_EQ(bytes, first) << threads << " threads";
  }
}

// examples/<name>.parts: the --part NAME=FILE arguments a scene needs, one a line.
std::string part_arguments(const fs::path& scene) {
  fs::path parts = scene;
  parts.replace_extension(".parts");
  std::ifstream in(parts);
  std::string line, args;
  while (std::getline(in, line))
    if (!line.empty()) args += " --part " + line;
  return args;
}

TEST_F(Cli, ExamplesAreValid) {
  for (const auto& entry : fs::directory_iterator(fs::path(LIGHTCAST_SOURCE_DIR) / "examples")) {
    if (entry.path().extension() != ".json") continue;
    const std::string parts = part_arguments(entry.path());
    const fs::path out = dir_ / "out.json";
    const CliRun r = run("vertex-colors " + entry.path().string() + " -o " + out.string() + parts);
    EXPECT_EQ(r.exit_code, 0) << entry.path() << ": " << r.err;
    const fs::path png = dir_ / "out.png";
    const CliRun rr = run("render " + entry.path().string() + " -o " + png.string() + parts);
    EXPECT_EQ(rr.exit_code, 0) << entry.path() << ": " << rr.err;
    EXPECT_TRUE(fs::exists(png));
  }
}

TEST_F(Cli, PartsFeedFileGeometry) {
  const fs::path scene = dir_ / "tri.json";
  const fs::path obj = dir_ / "tri.obj";
  {
    std::ofstream(scene) << R"({"objects":[{"name":"t","file":{"format":"obj","part":"tri"}}]})";
    std::ofstream(obj) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  }
  const fs::path out = dir_ / "tri.colors.json";
  CliRun r = run("vertex-colors " + scene.string() + " -o " + out.string() +
                 " --part tri=" + obj.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto answer = nlohmann::json::parse(slurp(out));
  EXPECT_EQ(answer["objects"][0]["source_vertex"], nlohmann::json({0, 1, 2}));
  // Without the part: the attach_parts error, with its path.
  r = run("vertex-colors " + scene.string() + " -o " + out.string() + ".2");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("/objects/0/file/part: no multipart part is named \"tri\""),
            std::string::npos)
      << r.err;
  EXPECT_EQ(run("vertex-colors " + scene.string() + " --part tri").exit_code, 2);
  EXPECT_EQ(run("vertex-colors " + scene.string() + " --part =x").exit_code, 2);
  EXPECT_EQ(run("vertex-colors " + scene.string() + " --part tri=" + obj.string() +
                " --part tri=" + obj.string())
                .exit_code,
            2);
  EXPECT_EQ(run("vertex-colors " + scene.string() + " --part tri=/nonexistent/x.obj").exit_code, 1);
}

// --stats' lines, `<stage> <ms> ms[ ...]`, in order: name and milliseconds.
std::vector<std::pair<std::string, double>> stats_lines(const std::string& err) {
  std::vector<std::pair<std::string, double>> lines;
  std::istringstream in(err);
  std::string line;
  const std::regex stage(R"(([a-z]+) +([0-9]+\.[0-9]+) ms( .*)?)");
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_match(line, m, stage)) lines.emplace_back(m[1], std::stod(m[2]));
  }
  return lines;
}

TEST_F(Cli, StatsNameEveryStageOfTheProcess) {
  const fs::path scene =
      write("scene.json", R"({"objects":[{"name":"t","file":{"format":"obj","part":"tri"}}]})");
  const fs::path obj = write("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string part = " --part tri=" + obj.string();
  const struct {
    std::string command;
    std::vector<std::string> stages;
  } cases[] = {
      {"render " + scene.string() + " -o " + (dir_ / "out.png").string() + part,
       {"read", "parse", "load", "normals", "bvh", "trace", "shade", "encode", "write", "total"}},
      {"vertex-colors " + scene.string() + " -o " + (dir_ / "out.json").string() + part,
       {"read", "parse", "load", "normals", "shade", "encode", "write", "total"}},
  };
  for (const auto& c : cases) {
    const CliRun r = run(c.command + " --stats");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto lines = stats_lines(r.err);
    std::vector<std::string> names;
    double largest = 0;
    for (const auto& [name, ms] : lines) {
      names.push_back(name);
      EXPECT_GE(ms, 0.0) << name;
      if (name != "total") largest = std::max(largest, ms);
    }
    EXPECT_EQ(names, c.stages) << r.err;
    ASSERT_FALSE(lines.empty());
    EXPECT_GE(lines.back().second, largest) << r.err;  // total: the whole process
  }
  // The render's trace line says how many rays (1 sample a pixel of the default 640x480).
  const CliRun r = run(cases[0].command + " --stats");
  EXPECT_NE(r.err.find(" 307200 rays"), std::string::npos) << r.err;
  // Without --stats: nothing on stderr.
  EXPECT_EQ(run(cases[0].command).err, "");
}

// camera.fit goes through the same api functions: the CLI's image of a fit is that of the
// camera /v1/validate says it chose, and not that of the default camera.
TEST_F(Cli, RenderHonoursCameraFit) {
  const std::string objects =
      R"("image":{"width":32,"height":24},"lights":[{}],"objects":[{"primitive":{"type":"torus"},)"
      R"("transform":{"translate":[10,-4,2],"scale":[3,3,3]}}]})";
  const std::string fit = R"({"camera":{"fit":{"azimuth":45,"elevation":30}},)" + objects;
  const lightcast::api::Answer v = lightcast::api::validate_request(fit, lightcast::api::Limits{});
  ASSERT_EQ(v.status, 200) << v.body;
  const std::string chosen = nlohmann::json::parse(v.body)["scene"].dump();
  std::vector<std::string> images;
  for (const auto& [name, text] : {std::pair{"fit.json", fit}, std::pair{"chosen.json", chosen},
                                   std::pair{"default.json", "{" + objects}}) {
    const fs::path out = dir_ / (std::string(name) + ".png");
    const CliRun r = run("render " + write(name, text).string() + " -o " + out.string());
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.err;
    images.push_back(slurp(out));
  }
  EXPECT_EQ(images[0], images[1]);
  EXPECT_NE(images[0], images[2]);
}

}  // namespace
