// OBJ and binary little-endian PLY writers of the branch mesh and the leaf mesh. Both are
// byte-for-byte deterministic: numbers are printed with std::to_chars (the shortest text that
// reads back to the same float, independent of the locale) and PLY bytes are assembled explicitly
// in little-endian order. Files are written in chunks as the text is made (Output).
#include "ramus/leaves.hpp"
#include "ramus/mesh.hpp"
#include "ramus/wind.hpp"

#include <bit>
#include <charconv>
#include <cstring>
#include <fstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ramus {

namespace {

// Where a writer's bytes go: a string, or a file in chunks of about a megabyte, so that a whole
// mesh's text is never held at once. Lines are assembled in a small buffer and appended whole:
// one append per line, not one per number and separator.
class Output {
public:
    Output() = default;
    explicit Output(std::ofstream& file) : file_(&file) { text_.reserve(chunk + 4096); }

    std::string& text() { return text_; }
    // After each line or record: hands a full chunk to the file.
    void written() {
        if (file_ != nullptr && text_.size() >= chunk) flush();
    }
    void flush() {
        if (file_ == nullptr) return;
        file_->write(text_.data(), static_cast<std::streamsize>(text_.size()));
        text_.clear();
    }

private:
    static constexpr std::size_t chunk = std::size_t{1} << 20;
    std::string text_;
    std::ofstream* file_ = nullptr;
};

// One text line: numbers printed into a fixed buffer (the longest line, a leaf's `f` with nine
// indices, takes under 120 characters).
class Line {
public:
    Line& text(std::string_view s) {
        std::memcpy(end_, s.data(), s.size());
        end_ += s.size();
        return *this;
    }
    Line& put(char c) {
        *end_++ = c;
        return *this;
    }
    // The shortest text that reads back to the same float (std::to_chars: locale-independent).
    Line& number(float value) {
        end_ = std::to_chars(end_, buffer_ + sizeof buffer_, value).ptr;
        return *this;
    }
    // A non-negative index, two digits at a time (to_chars of an int64 costs several times more).
    Line& number(std::uint64_t value) {
        char digits[20];
        char* p = digits + sizeof digits;
        while (value >= 100) {
            const auto pair = static_cast<std::size_t>(value % 100) * 2;
            value /= 100;
            *--p = two_digits[pair + 1];
            *--p = two_digits[pair];
        }
        if (value >= 10) {
            const auto pair = static_cast<std::size_t>(value) * 2;
            *--p = two_digits[pair + 1];
            *--p = two_digits[pair];
        } else {
            *--p = static_cast<char>('0' + value);
        }
        return text({p, static_cast<std::size_t>(digits + sizeof digits - p)});
    }
    void end(Output& out) {
        *end_++ = '\n';
        out.text().append(buffer_, end_);
        end_ = buffer_;
        out.written();
    }

private:
    static constexpr char two_digits[] = "00010203040506070809101112131415161718192021222324"
                                         "25262728293031323334353637383940414243444546474849"
                                         "50515253545556575859606162636465666768697071727374"
                                         "75767778798081828384858687888990919293949596979899";
    char buffer_[192];
    char* end_ = buffer_;
};

// One binary record (a PLY vertex or face), little-endian byte by byte, appended whole.
class Record {
public:
    Record& le32(std::uint32_t value) {
        if constexpr (std::endian::native == std::endian::little) {
            std::memcpy(end_, &value, 4); // one store
        } else {
            end_[0] = static_cast<char>(value & 0xFF);
            end_[1] = static_cast<char>((value >> 8) & 0xFF);
            end_[2] = static_cast<char>((value >> 16) & 0xFF);
            end_[3] = static_cast<char>((value >> 24) & 0xFF);
        }
        end_ += 4;
        return *this;
    }
    // `count` 32-bit words in a row (nullptr: zeros).
    Record& le32s(const std::uint32_t* words, std::size_t count) {
        if (words == nullptr) {
            std::memset(end_, 0, 4 * count);
            end_ += 4 * count;
        } else if constexpr (std::endian::native == std::endian::little) {
            std::memcpy(end_, words, 4 * count);
            end_ += 4 * count;
        } else {
            for (std::size_t k = 0; k < count; ++k)
                le32(words[k]);
        }
        return *this;
    }
    Record& le_float(float value) { return le32(std::bit_cast<std::uint32_t>(value)); }
    Record& byte(std::uint8_t value) {
        *end_++ = static_cast<char>(value);
        return *this;
    }
    void end(Output& out) {
        out.text().append(buffer_, end_);
        end_ = buffer_;
        out.written();
    }

private:
    char buffer_[512]; // a record: a leaf vertex with its wind data is 41 numbers, 164 bytes
    char* end_ = buffer_;
};

bool ends_with(std::string_view text, std::string_view suffix) {
    if (text.size() < suffix.size()) return false;
    for (std::size_t i = 0; i < suffix.size(); ++i) {
        char c = text[text.size() - suffix.size() + i];
        if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
        if (c != suffix[i]) return false;
    }
    return true;
}

// The PLY faces both meshes share: three int32 corners and an int32 colour per triangle
// (cpfg's default colour where a triangle has none), then the texture id where `textures` has
// one per triangle (the branch mesh of a grammar with @Tx).
template <typename Triangles, typename Colours>
void ply_faces(Output& out, const Triangles& triangles, const Colours& colours, std::size_t count,
               const std::vector<std::int32_t>* textures = nullptr) {
    const bool with_textures = textures != nullptr && textures->size() == count && count > 0;
    Record face;
    for (std::size_t t = 0; t < count; ++t) {
        face.byte(3);
        for (std::size_t k = 0; k < 3; ++k)
            face.le32(static_cast<std::uint32_t>(triangles[3 * t + k]));
        face.le32(static_cast<std::uint32_t>(
            t < colours.size() ? colours[t] : std::int32_t{Polygon::default_colour}));
        if (with_textures) face.le32(static_cast<std::uint32_t>((*textures)[t]));
        face.end(out);
    }
}

// The wind data's PLY vertex properties (header lines) and one vertex's values.
std::string wind_ply_header(const std::vector<WindField>& fields) {
    std::string out;
    for (const WindField& field : fields) {
        const char* type = field.ints ? "int" : "float";
        if (field.components == 1) {
            out += std::string("property ") + type + " " + field.name + "\n";
            continue;
        }
        for (const char* axis : {"_x", "_y", "_z"})
            out += std::string("property ") + type + " " + field.name + axis + "\n";
    }
    return out;
}

// The wind data as PLY writes them: per field, its 32-bit words (an int32 or a float's bits:
// both are written as their four bytes), or none where the field is shorter than the mesh
// (written as zeros).
struct WindColumn {
    const std::uint32_t* words;
    std::size_t components;
};

std::vector<WindColumn> wind_columns(const std::vector<WindField>& fields, std::size_t vertices) {
    std::vector<WindColumn> columns;
    for (const WindField& field : fields) {
        const auto components = static_cast<std::size_t>(field.components);
        const std::size_t size = field.ints ? field.ints->size() : field.floats->size();
        const void* data = field.ints ? static_cast<const void*>(field.ints->data())
                                      : static_cast<const void*>(field.floats->data());
        columns.push_back(
            {size >= components * vertices ? static_cast<const std::uint32_t*>(data) : nullptr,
             components});
    }
    return columns;
}

void wind_vertex(Record& record, const std::vector<WindColumn>& columns, std::size_t v) {
    for (const WindColumn& column : columns)
        record.le32s(column.words ? column.words + column.components * v : nullptr,
                     column.components);
}

std::vector<WindField> wind_fields_of(const WindAttributes* wind) {
    return wind != nullptr && wind->size() > 0 ? wind_fields(*wind) : std::vector<WindField>{};
}

// "element vertex N ... element face M ... end_header" around the vertex properties given.
std::string ply_header(const char* comment, std::size_t vertices, std::string_view properties,
                       std::size_t triangles, bool textures = false) {
    std::string out = "ply\nformat binary_little_endian 1.0\ncomment ";
    out += comment;
    out += "\nelement vertex " + std::to_string(vertices) + "\n";
    out += properties;
    out += "element face " + std::to_string(triangles) +
           "\nproperty list uchar int vertex_indices\nproperty int colour\n";
    if (textures) out += "property int texture\n";
    out += "end_header\n";
    return out;
}

// The corners' vt numbers for the branch OBJ: one vt per distinct corner UV, numbered from 1 in
// the order of first use, so that the corners sharing a vertex and a UV share one vt. An open
// addressing table on the UV's bits (0 marks a free slot), kept at most half full.
class UvNumbering {
public:
    explicit UvNumbering(std::size_t expected) {
        std::size_t size = 16;
        while (size < 2 * expected)
            size *= 2;
        resize(size);
    }
    // The number of the UV (u, v), and whether it is new.
    std::pair<std::uint32_t, bool> number(float u, float v) {
        const std::uint64_t key = (std::uint64_t{std::bit_cast<std::uint32_t>(u)} << 32) |
                                  std::bit_cast<std::uint32_t>(v);
        for (std::size_t i = slot(key);; i = (i + 1) & mask_) {
            if (numbers_[i] == 0) {
                keys_[i] = key;
                numbers_[i] = ++count_;
                if (2 * count_ > keys_.size()) grow();
                return {count_, true};
            }
            if (keys_[i] == key) return {numbers_[i], false};
        }
    }

private:
    std::size_t slot(std::uint64_t key) const {
        return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> shift_);
    }
    void resize(std::size_t size) {
        keys_.assign(size, 0);
        numbers_.assign(size, 0);
        mask_ = size - 1;
        shift_ = 64 - std::countr_zero(size);
    }
    void grow() {
        std::vector<std::uint64_t> keys = std::move(keys_);
        std::vector<std::uint32_t> numbers = std::move(numbers_);
        resize(2 * keys.size());
        for (std::size_t j = 0; j < keys.size(); ++j) {
            if (numbers[j] == 0) continue;
            std::size_t i = slot(keys[j]);
            while (numbers_[i] != 0)
                i = (i + 1) & mask_;
            keys_[i] = keys[j];
            numbers_[i] = numbers[j];
        }
    }

    std::vector<std::uint64_t> keys_;
    std::vector<std::uint32_t> numbers_;
    std::size_t mask_ = 0;
    int shift_ = 64;
    std::uint32_t count_ = 0;
};

void branch_obj(const Mesh& mesh, Output& out) {
    out.text() += "# ramus direct mesh\n";
    Line line;
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
        const float* p = mesh.positions.data() + 3 * v;
        line.text("v ").number(p[0]).put(' ').number(p[1]).put(' ').number(p[2]).end(out);
    }
    const bool uvs =
        !mesh.corner_uvs.empty() && mesh.corner_uvs.size() == 6 * mesh.triangle_count();
    std::vector<std::uint32_t> corner_vt;
    if (uvs) {
        UvNumbering numbering(mesh.vertex_count() + mesh.vertex_count() / 2);
        corner_vt.resize(3 * mesh.triangle_count());
        for (std::size_t c = 0; c < corner_vt.size(); ++c) {
            // + 0.0f: -0 and 0 are one UV
            const float u = mesh.corner_uvs[2 * c] + 0.0f, v = mesh.corner_uvs[2 * c + 1] + 0.0f;
            const auto [number, added] = numbering.number(u, v);
            if (added) line.text("vt ").number(u).put(' ').number(v).end(out);
            corner_vt[c] = number;
        }
    }
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        line.put('f');
        for (std::size_t k = 0; k < 3; ++k) {
            line.put(' ').number(std::uint64_t(mesh.triangles[3 * t + k]) + 1);
            if (uvs) line.put('/').number(std::uint64_t{corner_vt[3 * t + k]});
        }
        line.end(out);
    }
}

void branch_ply(const Mesh& mesh, const WindAttributes* wind, Output& out) {
    const std::vector<WindField> fields = wind_fields_of(wind);
    const std::size_t vertices = mesh.vertex_count(), triangles = mesh.triangle_count();
    // The seam blend's weight is per vertex, so it fits PLY (its second map, per corner, does not).
    const bool blend = vertices > 0 && mesh.seam_blend.size() == vertices;
    out.text() +=
        ply_header("ramus direct mesh", vertices,
                   "property float x\nproperty float y\nproperty float z\n"
                   "property float radius\nproperty int branch_order\n"
                   "property float distance\n" +
                       wind_ply_header(fields) + (blend ? "property float seam_blend\n" : ""),
                   triangles, triangles > 0 && mesh.texture.size() == triangles);
    auto attribute = [](const auto& values, std::size_t v) {
        return v < values.size() ? values[v]
                                 : typename std::decay_t<decltype(values)>::value_type{};
    };
    const std::vector<WindColumn> wind_data = wind_columns(fields, vertices);
    Record vertex;
    for (std::size_t v = 0; v < vertices; ++v) {
        const float* p = mesh.positions.data() + 3 * v;
        vertex.le_float(p[0]).le_float(p[1]).le_float(p[2]).le_float(attribute(mesh.radius, v));
        vertex.le32(static_cast<std::uint32_t>(attribute(mesh.branch_order, v)))
            .le_float(attribute(mesh.distance, v));
        wind_vertex(vertex, wind_data, v);
        if (blend) vertex.le_float(mesh.seam_blend[v]);
        vertex.end(out);
    }
    ply_faces(out, mesh.triangles, mesh.colour, triangles, &mesh.texture);
}

void leaf_obj(const LeafMesh& mesh, Output& out) {
    out.text() += "# ramus leaf mesh\n";
    Line line;
    const std::size_t vertices = mesh.vertex_count();
    for (std::size_t v = 0; v < vertices; ++v) {
        const float* p = mesh.positions.data() + 3 * v;
        line.text("v ").number(p[0]).put(' ').number(p[1]).put(' ').number(p[2]).end(out);
    }
    for (std::size_t v = 0; v < vertices; ++v)
        line.text("vt ").number(mesh.uvs[2 * v]).put(' ').number(mesh.uvs[2 * v + 1]).end(out);
    for (std::size_t v = 0; v < vertices; ++v) {
        const float* n = mesh.normals.data() + 3 * v;
        line.text("vn ").number(n[0]).put(' ').number(n[1]).put(' ').number(n[2]).end(out);
    }
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        line.put('f');
        for (std::size_t k = 0; k < 3; ++k) {
            const std::uint64_t index = std::uint64_t(mesh.triangles[3 * t + k]) + 1;
            line.put(' ').number(index).put('/').number(index).put('/').number(index);
        }
        line.end(out);
    }
}

void leaf_ply(const LeafMesh& mesh, const WindAttributes* wind, Output& out) {
    const std::vector<WindField> fields = wind_fields_of(wind);
    const std::size_t vertices = mesh.vertex_count(), triangles = mesh.triangle_count();
    out.text() += ply_header("ramus leaf mesh", vertices,
                             "property float x\nproperty float y\nproperty float z\n"
                             "property float nx\nproperty float ny\nproperty float nz\n"
                             "property float s\nproperty float t\n" +
                                 wind_ply_header(fields),
                             triangles);
    const std::vector<WindColumn> wind_data = wind_columns(fields, vertices);
    Record vertex;
    for (std::size_t v = 0; v < vertices; ++v) {
        for (std::size_t k = 0; k < 3; ++k)
            vertex.le_float(mesh.positions[3 * v + k]);
        for (std::size_t k = 0; k < 3; ++k)
            vertex.le_float(mesh.normals[3 * v + k]);
        vertex.le_float(mesh.uvs[2 * v]).le_float(mesh.uvs[2 * v + 1]);
        wind_vertex(vertex, wind_data, v);
        vertex.end(out);
    }
    ply_faces(out, mesh.triangles, mesh.colours, triangles);
}

template <typename Write> std::string to_string(Write write) {
    Output out;
    write(out);
    return std::move(out.text());
}

// Streams `write`'s output into `path` in chunks.
template <typename Write> void to_file(const std::string& path, Write write) {
    std::ofstream file(path, std::ios::binary);
    if (!file) throw Error(path + ": cannot write file");
    Output out(file);
    write(out);
    out.flush();
    file.close();
    if (!file) throw Error(path + ": cannot write file");
}

enum class Format { obj, ply };

// The format by the path's extension (`what` names the mesh in the error).
Format format_of(const std::string& path, const char* what) {
    if (ends_with(path, ".obj")) return Format::obj;
    if (ends_with(path, ".ply")) return Format::ply;
    throw Error(path + ": unknown mesh format" + what + " (use .obj or .ply)");
}

} // namespace

std::string mesh_to_obj(const Mesh& mesh) {
    return to_string([&](Output& out) { branch_obj(mesh, out); });
}

std::string mesh_to_ply(const Mesh& mesh) {
    return to_string([&](Output& out) { branch_ply(mesh, nullptr, out); });
}

std::string mesh_to_ply(const Mesh& mesh, const WindAttributes& wind) {
    return to_string([&](Output& out) { branch_ply(mesh, &wind, out); });
}

std::string leaf_mesh_to_obj(const LeafMesh& mesh) {
    return to_string([&](Output& out) { leaf_obj(mesh, out); });
}

std::string leaf_mesh_to_ply(const LeafMesh& mesh) {
    return to_string([&](Output& out) { leaf_ply(mesh, nullptr, out); });
}

std::string leaf_mesh_to_ply(const LeafMesh& mesh, const WindAttributes& wind) {
    return to_string([&](Output& out) { leaf_ply(mesh, &wind, out); });
}

void write_mesh(const Mesh& mesh, const std::string& path, const WindAttributes& wind) {
    const Format format = format_of(path, "");
    to_file(path, [&](Output& out) {
        format == Format::obj ? branch_obj(mesh, out) : branch_ply(mesh, &wind, out);
    });
}

void write_mesh(const Mesh& mesh, const std::string& path) {
    write_mesh(mesh, path, WindAttributes{});
}

void write_leaf_mesh(const LeafMesh& mesh, const std::string& path, const WindAttributes& wind) {
    const Format format = format_of(path, " for the leaves");
    to_file(path, [&](Output& out) {
        format == Format::obj ? leaf_obj(mesh, out) : leaf_ply(mesh, &wind, out);
    });
}

void write_leaf_mesh(const LeafMesh& mesh, const std::string& path) {
    write_leaf_mesh(mesh, path, WindAttributes{});
}

} // namespace ramus
