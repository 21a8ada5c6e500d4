// lightcast: the command line. `lightcast vertex-colors scene.json [-o out.json]`,
// `lightcast render scene.json -o out.png`.
// Same code path as the server: api parses, core shades, api encodes.
#include <tbb/task_arena.h>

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
#include "lightcast/version.h"

namespace {

constexpr const char* kUsage =
    "usage: lightcast <command> [options]\n"
    "\n"
    "commands:\n"
    "  vertex-colors SCENE.json [-o OUT.json]   light every vertex; the per-vertex colours answer\n"
    "                                           of API.md (stdout without -o)\n"
    "  render SCENE.json -o OUT.png             render the image; the format is output.format,\n"
    "                                           else the extension (.png .jpg .tif .exr)\n"
    "\n"
    "options:\n"
    "  -o, --output FILE                        where the answer goes\n"
    "  --threads N                              worker threads (default: all cores)\n"
    "  --stats                                  print where the time went (render) on stderr\n"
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

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << kUsage;
    return 2;
  }
  const std::string command = argv[1];
  if (command == "--help" || command == "-h") {
    std::cout << kUsage;
    return 0;
  }
  if (command == "--version") {
    std::cout << "lightcast " << lightcast::kVersion << "\n";
    return 0;
  }
  if (command != "vertex-colors" && command != "render") {
    std::cerr << "lightcast: unknown command '" << command << "'\n" << kUsage;
    return 2;
  }
  std::string input, output;
  int threads = 0;
  bool print_stats = false;
  lightcast::api::Limits limits;
  lightcast::api::FileParts parts;  // --part NAME=FILE, read below
  std::vector<std::pair<std::string, std::string>> part_files;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if ((arg == "-o" || arg == "--output") && i + 1 < argc) {
      output = argv[++i];
    } else if (arg == "--threads" && i + 1 < argc) {
      char* end = nullptr;
      const long n = std::strtol(argv[++i], &end, 10);
      if (!end || *end || n < 1 || n > 1024) {
        std::cerr << "lightcast: --threads needs a number from 1 to 1024\n";
        return 2;
      }
      threads = static_cast<int>(n);
    } else if (arg == "--max-request-memory" && i + 1 < argc) {
      char* end = nullptr;
      const long long mib = std::strtoll(argv[++i], &end, 10);
      if (!end || *end || mib < 1 || mib > (1ll << 20)) {
        std::cerr << "lightcast: --max-request-memory needs MiB from 1 to 1048576\n";
        return 2;
      }
      limits.max_request_memory = static_cast<size_t>(mib) << 20;
    } else if (arg == "--stats") {
      print_stats = true;
    } else if (arg == "--part" && i + 1 < argc) {
      const std::string spec = argv[++i];
      const size_t eq = spec.find('=');
      if (eq == 0 || eq == std::string::npos || eq + 1 == spec.size()) {
        std::cerr << "lightcast: --part needs NAME=FILE, got '" << spec << "'\n";
        return 2;
      }
      part_files.emplace_back(spec.substr(0, eq), spec.substr(eq + 1));
    } else if (input.empty() && (arg == "-" || arg.empty() || arg[0] != '-')) {
      input = arg;
    } else {
      std::cerr << "lightcast: unexpected argument '" << arg << "'\n" << kUsage;
      return 2;
    }
  }
  if (input.empty()) {
    std::cerr << "lightcast: " << command << " needs a scene file\n" << kUsage;
    return 2;
  }
  std::optional<lightcast::ImageFormat> extension_format;
  if (command == "render") {
    if (output.empty()) {
      std::cerr << "lightcast: render needs -o OUT (an image file)\n";
      return 2;
    }
    extension_format = lightcast::api::format_from_extension(output);
  }
  std::string body, error;
  if (!read_input(input, body, error)) {
    std::cerr << "lightcast: " << error << "\n";
    return 1;
  }
  for (const auto& [name, path] : part_files) {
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
  lightcast::RenderStats stats;
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  lightcast::api::Answer result;
  arena.execute([&] {
    // The parts go through attach_parts exactly as the server's multipart parts do.
    result = command == "render"
                 ? lightcast::api::render_request(body, parts, limits, extension_format, &stats)
                 : lightcast::api::vertex_colors_request(body, parts, limits);
  });
  if (!result.ok()) {
    const auto& e = result.error;
    std::cerr << "lightcast: " << (e.path.empty() ? "" : e.path + ": ") << e.message << "\n"
              << result.body << "\n";
    return 1;
  }
  if (print_stats && command == "render") {
    std::cerr << "vertex " << stats.vertex_ms << " ms, setup " << stats.setup_ms << " ms, bvh "
              << stats.build_ms << " ms, trace " << stats.trace_ms << " ms (thread sum), shade "
              << stats.shade_ms << " ms (thread sum), render total " << stats.total_ms << " ms, "
              << stats.rays << " rays\n";
  }
  if (output.empty()) {
    std::cout << result.body << "\n";
    return std::cout.good() ? 0 : 1;
  }
  if (!lightcast::cli::write_file_atomically(output, result.body, error)) {
    std::cerr << "lightcast: " << error << "\n";
    return 1;
  }
  return 0;
}
