// read_obj: Wavefront OBJ positions and faces, through tinyobjloader.
//
// tinyobjloader reads what it can and says little: a vertex line with a
// word in place of a number gets a 0 there, and a face that names a vertex
// past the end is only a warning that carries the file's last line. A
// render must not silently change shape, so the vertex and face lines are
// checked here first, each problem with its own line; tinyobjloader then
// reads the file. Faces are fanned here too (tinyobjloader's triangulation
// splits quads by their shorter diagonal), so that a polygon's triangles
// are always (0, k, k + 1).
#include <tiny_obj_loader.h>

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <string_view>

#include "scene/mesh.hpp"

namespace strata {
namespace {

namespace fs = std::filesystem;

// tinyobjloader keeps a face's vertex count in an unsigned char.
constexpr std::size_t kMaxFaceVertices = 255;

std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    if (i >= line.size() || line[i] == '#') break;  // the rest is a comment
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

bool is_number(std::string_view s) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);  // from_chars takes no '+'
  double v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && end == s.data() + s.size() && std::isfinite(v);
}

std::optional<long long> integer(std::string_view s) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  long long v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || v < INT_MIN || v > INT_MAX)
    return std::nullopt;
  return v;
}

// A face's vertex reference: v, v/vt, v//vn or v/vt/vn. Returns the
// position index, 0-based, or throws.
long long face_vertex(std::string_view ref, long long defined, int line) {
  const std::string bad = "'" + std::string(ref) +
                          "' is not a face vertex: write v, v/vt, v//vn or v/vt/vn with indices "
                          "from 1 (or negative, counting back from the last vertex)";
  std::vector<std::string_view> parts;
  for (std::size_t at = 0;;) {
    const std::size_t slash = ref.find('/', at);
    parts.push_back(ref.substr(at, slash == std::string_view::npos ? slash : slash - at));
    if (slash == std::string_view::npos) break;
    at = slash + 1;
  }
  if (parts.size() > 3) throw MeshError(line, bad);
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i == 1 && parts[i].empty() && parts.size() == 3) continue;  // v//vn
    auto v = integer(parts[i]);
    if (!v) throw MeshError(line, bad);
    if (*v == 0)
      throw MeshError(line, "'" + std::string(ref) + "' has the index 0; OBJ indices start at 1");
  }
  const long long v = *integer(parts[0]);
  if (v > 0) return v - 1;
  if (-v > defined)
    throw MeshError(line, "'" + std::string(ref) + "' counts back past the first vertex (" +
                              std::to_string(defined) + " are defined above this line)");
  return defined + v;
}

// The lines tinyobjloader would read past: vertices that are not three or
// more finite numbers, faces of fewer than three vertices or malformed
// references, and indices past the vertices the file defines.
void check_lines(std::string_view text) {
  long long vertices = 0;
  struct Highest {
    long long index;
    int line;
  };
  std::vector<Highest> faces;  // each face line's highest index
  int line = 0;
  for (std::size_t at = 0; at < text.size();) {
    // Lines end in \n, \r\n or \r, as tinyobjloader counts them.
    std::size_t end = text.find_first_of("\r\n", at);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view l = text.substr(at, end - at);
    at = end + (end + 1 < text.size() && text[end] == '\r' && text[end + 1] == '\n' ? 2 : 1);
    ++line;
    const auto w = words(l);
    if (w.empty()) continue;
    if (w[0] == "v") {
      if (w.size() < 4)
        throw MeshError(line, "a vertex (v) line needs three numbers x y z, got " +
                                  std::to_string(w.size() - 1));
      for (std::size_t i = 1; i < w.size(); ++i)
        if (!is_number(w[i]))
          throw MeshError(line, "'" + std::string(w[i]) + "' in a vertex (v) line is not a number");
      ++vertices;
    } else if (w[0] == "f") {
      if (w.size() < 4)
        throw MeshError(line, "a face (f) line needs at least three vertices, got " +
                                  std::to_string(w.size() - 1));
      if (w.size() - 1 > kMaxFaceVertices)
        throw MeshError(line, "a face of " + std::to_string(w.size() - 1) +
                                  " vertices is more than tinyobjloader reads (255); split it");
      long long highest = 0;
      for (std::size_t i = 1; i < w.size(); ++i)
        highest = std::max(highest, face_vertex(w[i], vertices, line));
      faces.push_back({highest, line});
    }
  }
  // Positive indices may name vertices defined further down.
  for (const Highest& f : faces)
    if (f.index >= vertices)
      throw MeshError(f.line, "the face names vertex " + std::to_string(f.index + 1) +
                                  ", but the file defines " + std::to_string(vertices));
}

// "... line 12 ..." in tinyobjloader's messages, scanned by hand: a message
// may quote the file's text, and std::regex recurses once per character.
int line_in(const std::string& message) {
  for (std::size_t at = message.find("line"); at != std::string::npos;
       at = message.find("line", at + 1)) {
    std::size_t i = at + 4;
    if (i < message.size() && message[i] == ':') ++i;
    if (i >= message.size() || message[i] != ' ') continue;
    ++i;
    long long n = 0;
    std::size_t digits = 0;
    for (; i < message.size() && message[i] >= '0' && message[i] <= '9' && digits < 10; ++i, ++digits)
      n = n * 10 + (message[i] - '0');
    if (digits > 0 && digits < 10) return static_cast<int>(n);
  }
  return 0;
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '.')) s.pop_back();
  return s;
}

}  // namespace

Mesh read_obj(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw MeshError(0, "the file does not exist");
  if (fs::is_directory(path, ec)) throw MeshError(0, "is a directory, not an OBJ file");
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) throw MeshError(0, "the file cannot be read (check its permissions)");
  std::stringstream bytes;
  bytes << in.rdbuf();
  const std::string text = bytes.str();
  check_lines(text);

  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn, err;
  std::istringstream stream(text);
  // No material reader: mtllib lines are skipped, a render's materials
  // come from its config.
  if (!tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &stream, nullptr,
                        /*triangulate=*/false))
    throw MeshError(line_in(err), trimmed(err));

  Mesh mesh;
  const std::size_t n = attrib.vertices.size() / 3;
  mesh.positions.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    mesh.positions.push_back(
        {attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2]});
  for (const tinyobj::shape_t& s : shapes) {
    std::size_t at = 0;
    for (const unsigned char count : s.mesh.num_face_vertices) {
      const auto index = [&](std::size_t k) {
        const int v = s.mesh.indices[at + k].vertex_index;
        // check_lines has refused these; this guards the cast.
        if (v < 0 || static_cast<std::size_t>(v) >= n)
          throw MeshError(0, "a face names vertex " + std::to_string(v + 1) +
                                 ", but the file defines " + std::to_string(n));
        return static_cast<std::uint32_t>(v);
      };
      for (std::size_t k = 1; k + 1 < count; ++k)
        mesh.triangles.push_back({index(0), index(k), index(k + 1)});
      at += count;
    }
  }
  if (mesh.triangles.empty())
    throw MeshError(0, "holds no faces (f lines); a mesh needs at least one triangle");
  return mesh;
}

}  // namespace strata
