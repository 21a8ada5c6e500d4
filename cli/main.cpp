// lightcast: the command line. `lightcast vertex-colors scene.json [-o out.json]`,
// `lightcast render scene.json -o out.png`.
// Same code path as the server: api parses, core shades, api encodes.
#include <tbb/task_arena.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "api/image_encoder.h"
#include "api/limits.h"
#include "api/requests.h"
#include "cli/output_file.h"
#include "cli/stage_report.h"
#include "cli/view_files.h"
#include "core/stage_times.h"
#include "lightcast/version.h"

namespace {

constexpr const char* kUsage =
    "usage: lightcast <command> [options]\n"
    "\n"
    "commands:\n"
    "  vertex-colors SCENE.json [-o OUT.json]   light every vertex; the per-vertex colours answer\n"
    "                                           of API.md (stdout without -o); a GLB with the\n"
    "                                           lighting baked in for -o OUT.glb, unless\n"
    "                                           vertex_output.format says otherwise\n"
    "  render SCENE.json -o OUT.png             render the image; the format is output.format,\n"
    "                                           else the extension (.png .jpg .tif .exr .webp);\n"
    "                                           with views or a turntable one file per view,\n"
    "                                           OUT-0.png, OUT-1.png, ... (output.animated: one\n"
    "                                           animated PNG, OUT)\n"
    "\n"
    "options:\n"
    "  -o, --output FILE                        where the answer goes\n"
    "  --threads N                              worker threads (default: all cores)\n"
    "  --stats                                  print where the time went on stderr, stage by\n"
    "                                           stage (read, parse, ..., write), wall clock\n"
    "  --max-request-memory MIB                 memory the request may take (default 1536, the\n"
    "                                           server's default); more: refused with 413\n"
    "  --part NAME=FILE                         a model file for the scene's \"part\": NAME, as a\n"
    "                                           multipart part (repeatable; the server's path)\n"
    "  --help                                   this text\n"
    "  --version                                the version\n"
    "\n"
    "SCENE may be - for standard input. On a bad scene lightcast prints the error (with the JSON\n"
    "Pointer of the field) on stderr, exits 1 and writes no output file.\n";

bool read_input(const std::string& path, std::string& body, std::string& error) {
  if (path == "-") {
    std::ostringstream ss;
    ss << std::cin.rdbuf();
    body = ss.str();
    return true;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = "cannot open " + path;
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  body = ss.str();
  return true;
}

// A command to run, with its options.
struct CliOptions {
  std::string command;  // "vertex-colors" or "render"
  std::string input;    // SCENE; "-" for standard input
  std::string output;   // -o; empty: standard output (vertex-colors only)
  int threads = 0;      // --threads; 0: all cores
  bool print_stats = false;
  lightcast::api::Limits limits;
  std::vector<std::pair<std::string, std::string>> part_files;  // --part NAME=FILE, in order
};

// What the command line asks for: a command, --help, --version, or a usage error (the way
// server/config.h's ConfigResult does for lightcast-server).
struct ParsedArgs {
  std::optional<CliOptions> options;
  bool help = false;
  bool version = false;
  std::string error;  // for stderr (exit code 2): the problem, with the usage where it helps
};

ParsedArgs usage_error(std::string message) {
  ParsedArgs parsed;
  parsed.error = std::move(message);
  return parsed;
}

ParsedArgs parse_args(int argc, char** argv) {
  if (argc < 2) return usage_error(kUsage);
  ParsedArgs parsed;
  const std::string command = argv[1];
  if (command == "--help" || command == "-h") {
    parsed.help = true;
    return parsed;
  }
  if (command == "--version") {
    parsed.version = true;
    return parsed;
  }
  if (command != "vertex-colors" && command != "render")
    return usage_error("lightcast: unknown command '" + command + "'\n" + kUsage);
  CliOptions o;
  o.command = command;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if ((arg == "-o" || arg == "--output") && i + 1 < argc) {
      o.output = argv[++i];
    } else if (arg == "--threads" && i + 1 < argc) {
      char* end = nullptr;
      const long n = std::strtol(argv[++i], &end, 10);
      if (!end || *end || n < 1 || n > 1024)
        return usage_error("lightcast: --threads needs a number from 1 to 1024\n");
      o.threads = static_cast<int>(n);
    } else if (arg == "--max-request-memory" && i + 1 < argc) {
      char* end = nullptr;
      const long long mib = std::strtoll(argv[++i], &end, 10);
      if (!end || *end || mib < 1 || mib > (1ll << 20))
        return usage_error("lightcast: --max-request-memory needs MiB from 1 to 1048576\n");
      o.limits.max_request_memory = static_cast<size_t>(mib) << 20;
    } else if (arg == "--stats") {
      o.print_stats = true;
    } else if (arg == "--part" && i + 1 < argc) {
      const std::string spec = argv[++i];
      const size_t eq = spec.find('=');
      if (eq == 0 || eq == std::string::npos || eq + 1 == spec.size())
        return usage_error("lightcast: --part needs NAME=FILE, got '" + spec + "'\n");
      o.part_files.emplace_back(spec.substr(0, eq), spec.substr(eq + 1));
    } else if (o.input.empty() && (arg == "-" || arg.empty() || arg[0] != '-')) {
      o.input = arg;
    } else {
      return usage_error("lightcast: unexpected argument '" + arg + "'\n" + kUsage);
    }
  }
  if (o.input.empty())
    return usage_error("lightcast: " + command + " needs a scene file\n" + kUsage);
  if (command == "render" && o.output.empty())
    return usage_error("lightcast: render needs -o OUT (an image file)\n");
  parsed.options = std::move(o);
  return parsed;
}

// Reads SCENE into `body` and the --part files into `parts`; 0, or the exit code after saying
// why not on stderr.
int read_request(const CliOptions& o, std::string& body, lightcast::api::FileParts& parts) {
  std::string error;
  if (!read_input(o.input, body, error)) {
    std::cerr << "lightcast: " << error << "\n";
    return 1;
  }
  for (const auto& [name, path] : o.part_files) {
    std::string bytes;
    if (!read_input(path, bytes, error)) {
      std::cerr << "lightcast: --part " << name << ": " << error << "\n";
      return 1;
    }
    if (!parts.emplace(name, std::move(bytes)).second) {
      std::cerr << "lightcast: --part " << name << " is given twice\n";
      return 2;
    }
  }
  return 0;
}

// The per-vertex answer's format an output file's extension asks for: .glb a GLB, .json JSON.
std::optional<lightcast::VertexFormat> vertex_format_from_extension(const std::string& path) {
  const size_t dot = path.rfind('.');
  if (dot == std::string::npos || path.find_first_of("/\\", dot) != std::string::npos)
    return std::nullopt;
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == "glb") return lightcast::VertexFormat::glb;
  if (ext == "json") return lightcast::VertexFormat::json;
  return std::nullopt;
}

// The command, on its own arena of --threads threads.
lightcast::api::Answer compute(const CliOptions& o, const std::string& body,
                               const lightcast::api::FileParts& parts,
                               lightcast::RenderStats& stats, lightcast::StageTimes& times) {
  std::optional<lightcast::ImageFormat> extension_format;
  if (o.command == "render") extension_format = lightcast::api::format_from_extension(o.output);
  lightcast::api::RequestBody vertex_body{body, false, &parts};
  vertex_body.vertex_format = vertex_format_from_extension(o.output);
  tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::task_arena::automatic);
  lightcast::api::Answer result;
  arena.execute([&] {
    // The parts go through attach_parts exactly as the server's multipart parts do.
    result = o.command == "render"
                 ? lightcast::api::render_request(body, parts, o.limits, extension_format, &stats,
                                                  &times)
                 : lightcast::api::vertex_colors_request(vertex_body, o.limits, &times);
  });
  return result;
}

// Reads, computes and writes; `times` gets every stage it runs (read and write are the CLI's,
// the others the request's), `rays` the render's camera rays.
int run_stages(const CliOptions& o, lightcast::StageTimes& times, size_t& rays) {
  using lightcast::Stage, lightcast::StageClock;
  std::string body;
  lightcast::api::FileParts parts;
  {
    const StageClock clock(&times, Stage::read);
    if (const int failed = read_request(o, body, parts)) return failed;
  }
  lightcast::RenderStats stats;
  const lightcast::api::Answer result = compute(o, body, parts, stats, times);
  rays = stats.rays;
  if (!result.ok()) {
    const auto& e = result.error;
    std::cerr << "lightcast: " << (e.path.empty() ? "" : e.path + ": ") << e.message << "\n"
              << result.body << "\n";
    return 1;
  }
  const StageClock clock(&times, Stage::write);
  if (o.output.empty()) {
    std::cout << result.body;
    // A line end after JSON; a GLB goes out as it is.
    if (result.content_type == "application/json") std::cout << "\n";
    std::cout.flush();  // within the write stage
    return std::cout.good() ? 0 : 1;
  }
  std::string error;
  const auto views = lightcast::cli::mixed_part_bodies(result.content_type, result.body);
  for (size_t i = 0; i < views.size(); ++i) {
    if (!lightcast::cli::write_file_atomically(lightcast::cli::view_file_name(o.output, i),
                                               views[i], error)) {
      std::cerr << "lightcast: " << error << "\n";
      return 1;
    }
  }
  if (!views.empty()) return 0;
  if (!lightcast::cli::write_file_atomically(o.output, result.body, error)) {
    std::cerr << "lightcast: " << error << "\n";
    return 1;
  }
  return 0;
}

int run(const CliOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  lightcast::StageTimes times;
  size_t rays = 0;
  const int code = run_stages(o, times, rays);
  if (o.print_stats) {  // also for a request that failed: as far as it got
    times.add(lightcast::Stage::total,
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                  .count());
    std::cerr << lightcast::cli::stage_report(times, rays);
  }
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  const ParsedArgs parsed = parse_args(argc, argv);
  if (parsed.help) {
    std::cout << kUsage;
    return 0;
  }
  if (parsed.version) {
    std::cout << "lightcast " << lightcast::kVersion << "\n";
    return 0;
  }
  if (!parsed.options) {
    std::cerr << parsed.error;
    return 2;
  }
  return run(*parsed.options);
}
