#include "roverkit/camera/pds_model_io.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>

#include "roverkit/core/error.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/text_format.hpp"

namespace roverkit::camera {

namespace {

// ------------------------------------------------------------------------------ ODL reading

struct Element {
  std::string text;
  int line = 0;
  bool quoted = false;
};

struct Statement {
  std::string key;  // upper case
  int line = 0;
  std::vector<Element> elements;  // one for a scalar; the flattened members of a list
  bool is_list = false;
  std::vector<std::string> path;  // enclosing GROUP / OBJECT names, outermost first
};

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

class OdlReader {
 public:
  OdlReader(const std::string& text, std::string file) : s_(text), file_(std::move(file)) {}

  // Reads every statement up to END or the end of the text; `#` lines go to `comments`.
  std::vector<Statement> read(std::vector<std::string>& comments) {
    std::vector<Statement> out;
    std::vector<std::pair<std::string, std::string>> stack;  // (GROUP|OBJECT, name)
    while (true) {
      skip_space(&comments);
      if (at_end()) break;
      const int line = line_;
      const std::string key = read_word();
      if (key.empty()) fail(line, std::string("unexpected character '") + s_[pos_] + "'");
      const std::string ukey = upper(key);
      skip_space(nullptr);
      if (ukey == "END" && (at_end() || s_[pos_] != '=')) break;
      if (at_end() || s_[pos_] != '=') fail(line, "expected '=' after '" + key + "'");
      ++pos_;
      Statement st;
      st.key = ukey;
      st.line = line;
      read_value(st);
      if (ukey == "GROUP" || ukey == "OBJECT") {
        st.path = names(stack);
        stack.emplace_back(ukey, upper(scalar_text(st)));
        out.push_back(std::move(st));
        continue;
      }
      if (ukey == "END_GROUP" || ukey == "END_OBJECT") {
        const std::string kind = ukey.substr(4);
        if (stack.empty() || stack.back().first != kind) {
          fail(line, ukey + " without a matching " + kind);
        }
        if (!st.elements.empty() && upper(scalar_text(st)) != stack.back().second) {
          fail(line,
               ukey + " = " + scalar_text(st) + " closes " + kind + " = " + stack.back().second);
        }
        stack.pop_back();
        continue;
      }
      st.path = names(stack);
      out.push_back(std::move(st));
    }
    if (!stack.empty()) {
      fail(line_, stack.back().first + " = " + stack.back().second + " is never closed");
    }
    return out;
  }

 private:
  static std::vector<std::string> names(const std::vector<std::pair<std::string, std::string>>& s) {
    std::vector<std::string> n;
    for (const auto& e : s) n.push_back(e.second);
    return n;
  }

  std::string scalar_text(const Statement& st) const {
    if (st.is_list || st.elements.size() != 1) fail(st.line, st.key + " must be a single name");
    return st.elements.front().text;
  }

  [[noreturn]] void fail(int line, const std::string& msg) const {
    throw InputError(msg, file_, line);
  }

  bool at_end() const { return pos_ >= s_.size(); }

  void advance() {
    if (s_[pos_] == '\n') {
      ++line_;
      line_start_ = true;
    } else if (s_[pos_] != ' ' && s_[pos_] != '\t' && s_[pos_] != '\r') {
      line_start_ = false;
    }
    ++pos_;
  }

  // Whitespace, CR, /* comments */ and (at the start of a line) # comment lines.
  void skip_space(std::vector<std::string>* comments) {
    while (!at_end()) {
      const char c = s_[pos_];
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') {
        advance();
      } else if (c == '/' && pos_ + 1 < s_.size() && s_[pos_ + 1] == '*') {
        const int line = line_;
        const std::size_t end = s_.find("*/", pos_ + 2);
        if (end == std::string::npos) fail(line, "unterminated /* comment");
        while (pos_ < end + 2) advance();
      } else if (c == '#' && line_start_) {
        const std::size_t end = std::min(s_.find('\n', pos_), s_.size());
        if (comments != nullptr) comments->push_back(s_.substr(pos_, end - pos_));
        pos_ = end;
      } else {
        break;
      }
    }
  }

  static bool word_char(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == ':' || c == '^';
  }

  std::string read_word() {
    const std::size_t start = pos_;
    while (!at_end() && word_char(s_[pos_])) advance();
    return s_.substr(start, pos_ - start);
  }

  // A scalar: "quoted", 'quoted', or a bare token up to space , ) } ; then optional <units>.
  Element read_scalar() {
    skip_space(nullptr);
    if (at_end()) fail(line_, "missing value at the end of the file");
    Element e;
    e.line = line_;
    const char c = s_[pos_];
    if (c == '"' || c == '\'') {
      const std::size_t open = pos_;
      const std::size_t end = s_.find(c, open + 1);
      if (end == std::string::npos) fail(e.line, std::string("unterminated ") + c + " string");
      while (pos_ <= end) advance();  // through the closing quote, counting lines
      e.text = s_.substr(open + 1, end - open - 1);
      e.quoted = true;
    } else {
      const std::size_t start = pos_;
      while (!at_end()) {
        const char d = s_[pos_];
        if (d == ' ' || d == '\t' || d == '\r' || d == '\n' || d == ',' || d == ')' || d == '}' ||
            d == '(' || d == '{' || d == '<') {
          break;
        }
        advance();
      }
      e.text = s_.substr(start, pos_ - start);
      if (e.text.empty()) fail(e.line, "missing value");
    }
    skip_units();
    return e;
  }

  void skip_units() {
    const std::size_t save = pos_;
    const int save_line = line_;
    const bool save_start = line_start_;
    skip_inline_space();
    if (!at_end() && s_[pos_] == '<') {
      const std::size_t end = s_.find('>', pos_);
      if (end == std::string::npos) fail(line_, "unterminated <units>");
      while (pos_ <= end) advance();
      return;
    }
    pos_ = save;
    line_ = save_line;
    line_start_ = save_start;
  }

  void skip_inline_space() {
    while (!at_end() && (s_[pos_] == ' ' || s_[pos_] == '\t')) advance();
  }

  // A list ( ... ) or set { ... }, flattened into `out`; nested lists allowed.
  void read_list(std::vector<Element>& out, int depth) {
    const char open = s_[pos_];
    const char close = open == '(' ? ')' : '}';
    const int line = line_;
    if (depth > 8) fail(line, "lists nested too deeply");
    advance();
    skip_space(nullptr);
    if (!at_end() && s_[pos_] == close) {
      advance();
      skip_units();
      return;
    }
    while (true) {
      skip_space(nullptr);
      if (at_end()) fail(line, std::string("unterminated list: missing '") + close + "'");
      if (s_[pos_] == '(' || s_[pos_] == '{') {
        read_list(out, depth + 1);
      } else {
        out.push_back(read_scalar());
      }
      skip_space(nullptr);
      if (at_end()) fail(line, std::string("unterminated list: missing '") + close + "'");
      if (s_[pos_] == ',') {
        advance();
        continue;
      }
      if (s_[pos_] == close) {
        advance();
        skip_units();
        return;
      }
      fail(line, std::string("expected ',' or '") + close + "' in the list opened here, got '" +
                     s_[pos_] + "' on line " + std::to_string(line_));
    }
  }

  void read_value(Statement& st) {
    skip_space(nullptr);
    if (at_end()) fail(st.line, "missing value for '" + st.key + "'");
    if (s_[pos_] == '(' || s_[pos_] == '{') {
      st.is_list = true;
      read_list(st.elements, 0);
    } else {
      st.elements.push_back(read_scalar());
    }
  }

  const std::string& s_;
  std::string file_;
  std::size_t pos_ = 0;
  int line_ = 1;
  bool line_start_ = true;
};

// ---------------------------------------------------------------------------- the model

const char* const kStandardOrder[] = {"C", "A", "H", "V", "O", "R", "E", "T", "P"};

std::string canonical_id(const std::string& id) {
  const std::string u = upper(id);
  if (u == "MTYPE") return "T";
  if (u == "MPARM") return "P";
  return u;
}

bool is_component_id(const std::string& id) {
  return std::find_if(std::begin(kStandardOrder), std::end(kStandardOrder),
                      [&](const char* s) { return id == s; }) != std::end(kStandardOrder);
}

std::size_t expected_count(const std::string& id) { return id == "T" || id == "P" ? 1 : 3; }

// Image size from "image <W> samples x <H> lines" in a # header line.
void size_from_comments(const std::vector<std::string>& comments, int& width, int& height) {
  for (const std::string& c : comments) {
    const std::size_t at = c.find("image ");
    if (at == std::string::npos) continue;
    int w = 0;
    int h = 0;
    char samples[16] = {};
    char lines[16] = {};
    if (std::sscanf(c.c_str() + at, "image %d %15s x %d %15s", &w, samples, &h, lines) == 4 &&
        std::string(samples) == "samples" && std::string(lines).rfind("lines", 0) == 0 && w > 0 &&
        h > 0) {
      width = w;
      height = h;
      return;
    }
  }
}

int parse_size(const Statement& st, const std::string& file) {
  if (st.is_list || st.elements.size() != 1) {
    throw InputError(st.key + " must be a single integer", file, st.line);
  }
  const std::int64_t v = io::parse_int(st.elements[0].text, st.key, file, st.line);
  if (v <= 0 || v > 1000000) {
    throw InputError(st.key + " must be a positive image size, got " + st.elements[0].text, file,
                     st.line);
  }
  return static_cast<int>(v);
}

}  // namespace

const PdsComponent* PdsCameraModel::find(const std::string& id) const {
  for (const PdsComponent& c : components) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

Eigen::Vector3d PdsCameraModel::vector(const std::string& id) const {
  const PdsComponent* c = find(id);
  if (c == nullptr || c->values.size() != 3) {
    throw InputError(model_type + " model: missing component " + id, file, group_line);
  }
  return Eigen::Vector3d(c->values[0], c->values[1], c->values[2]);
}

PdsCameraModel parse_pds_camera_model(const std::string& text, const std::string& name) {
  std::vector<std::string> comments;
  const std::vector<Statement> all = OdlReader(text, name).read(comments);

  PdsCameraModel m;
  m.file = name;

  // Where the model is: the camera model group, or the top level.
  std::vector<std::string> where;  // path of the model's statements
  int groups = 0;
  for (const Statement& st : all) {
    if (st.key != "GROUP" || st.elements.size() != 1) continue;
    const std::string g = upper(st.elements[0].text);
    if (g == "GEOMETRIC_CAMERA_MODEL" || g == "GEOMETRIC_CAMERA_MODEL_PARMS") {
      if (++groups > 1) {
        throw InputError("more than one GEOMETRIC_CAMERA_MODEL group", name, st.line);
      }
      where = st.path;
      where.push_back(g);
      m.group_line = st.line;
    }
  }

  std::vector<std::string> ids;  // MODEL_COMPONENT_ID
  int ids_line = 0;
  std::vector<const Statement*> numbered;  // MODEL_COMPONENT_n
  std::vector<const Statement*> direct;    // C = (...), MTYPE = ...
  for (const Statement& st : all) {
    if (st.key == "PRODUCT_ID" && st.elements.size() == 1 && m.product_id.empty()) {
      m.product_id = st.elements[0].text;
    }
    if (st.key == "LINES" || st.key == "LINE_SAMPLES") {
      if (!st.path.empty() && st.path.back() == "IMAGE") {
        (st.key == "LINES" ? m.height : m.width) = parse_size(st, name);
      }
    }
    if (st.path != where) continue;
    if (st.key == "MODEL_TYPE") {
      if (st.is_list || st.elements.size() != 1) {
        throw InputError("MODEL_TYPE must be a single name", name, st.line);
      }
      m.model_type = upper(st.elements[0].text);
      m.model_type_line = st.line;
      if (m.model_type != "CAHV" && m.model_type != "CAHVOR" && m.model_type != "CAHVORE") {
        throw InputError("unknown MODEL_TYPE '" + st.elements[0].text + "' (CAHV, CAHVOR, CAHVORE)",
                         name, st.line);
      }
    } else if (st.key == "MODEL_COMPONENT_ID") {
      ids.clear();
      for (const Element& e : st.elements) ids.push_back(canonical_id(e.text));
      ids_line = st.line;
    } else if (st.key.rfind("MODEL_COMPONENT_", 0) == 0 &&
               st.key.find_first_not_of("0123456789", 16) == std::string::npos &&
               st.key.size() > 16) {
      numbered.push_back(&st);
    } else if (where.empty() && is_component_id(canonical_id(st.key)) && st.key.size() <= 5) {
      direct.push_back(&st);
    } else if (st.key == "REFERENCE_COORD_SYSTEM_NAME" && st.elements.size() == 1) {
      m.reference_frame = st.elements[0].text;
    }
  }
  if (!numbered.empty() && !direct.empty()) {
    throw InputError("both MODEL_COMPONENT_n and plain component statements", name,
                     direct.front()->line);
  }
  if (numbered.empty() && direct.empty()) {
    throw InputError(
        "no camera model: neither a GEOMETRIC_CAMERA_MODEL group with MODEL_COMPONENT_n nor "
        "C = (...) statements",
        name, m.group_line);
  }

  // The components.
  for (const Statement* st : numbered.empty() ? direct : numbered) {
    PdsComponent c;
    c.line = st->line;
    if (!numbered.empty()) {
      const int n = std::atoi(st->key.c_str() + 16);
      if (n < 1 || n > 9) throw InputError(st->key + ": no such component", name, st->line);
      if (!ids.empty()) {
        if (static_cast<std::size_t>(n) <= ids.size()) {
          c.id = ids[static_cast<std::size_t>(n) - 1];
        } else {
          // MSL labels list C..E in MODEL_COMPONENT_ID but still give T and P as components 8
          // and 9: past a list in the standard order, the standard order goes on.
          bool standard = true;
          for (std::size_t i = 0; i < ids.size(); ++i) standard &= ids[i] == kStandardOrder[i];
          if (!standard) {
            throw InputError(st->key + " has no entry in MODEL_COMPONENT_ID (line " +
                                 std::to_string(ids_line) + ")",
                             name, st->line);
          }
          c.id = kStandardOrder[n - 1];
        }
      } else {
        c.id = kStandardOrder[n - 1];
      }
      if (!is_component_id(c.id)) {
        throw InputError(st->key + ": unknown component id '" + c.id + "'", name, st->line);
      }
    } else {
      c.id = canonical_id(st->key);
    }
    if (m.find(c.id) != nullptr) {
      throw InputError("component " + c.id + " given twice", name, st->line);
    }
    const std::string what = st->key + (numbered.empty() ? "" : " (" + c.id + ")");
    for (const Element& e : st->elements) {
      if (e.quoted) {
        throw InputError(what + ": '" + e.text + "' is not a number", name, e.line);
      }
      c.values.push_back(io::parse_double(e.text, what, name, e.line));
    }
    if (c.values.size() != expected_count(c.id)) {
      throw InputError(what + " must have " + std::to_string(expected_count(c.id)) +
                           (expected_count(c.id) == 1 ? " number" : " numbers") + ", got " +
                           std::to_string(c.values.size()),
                       name, st->line);
    }
    m.components.push_back(std::move(c));
  }
  if (m.group_line == 0) m.group_line = m.components.front().line;

  // The type, given or inferred; then what it needs.
  if (m.model_type.empty()) {
    m.model_type = m.find("E") ? "CAHVORE" : (m.find("O") || m.find("R")) ? "CAHVOR" : "CAHV";
  }
  const std::string& type = m.model_type;
  const int type_line = m.model_type_line > 0 ? m.model_type_line : m.group_line;
  std::vector<std::string> needed = {"C", "A", "H", "V"};
  if (type != "CAHV") {
    needed.push_back("O");
    needed.push_back("R");
  }
  if (type == "CAHVORE") needed.push_back("E");
  for (std::size_t i = 0; i < needed.size(); ++i) {
    if (m.find(needed[i]) == nullptr) {
      throw InputError(type + " model: missing component " + needed[i] +
                           (numbered.empty() ? std::string()
                                             : " (MODEL_COMPONENT_" + std::to_string(i + 1) + ")"),
                       name, m.group_line);
    }
  }
  for (const PdsComponent& c : m.components) {
    const bool allowed = std::find(needed.begin(), needed.end(), c.id) != needed.end() ||
                         (type == "CAHVORE" && (c.id == "T" || c.id == "P"));
    if (!allowed) {
      throw InputError("a " + type + " model has no component " + c.id, name,
                       c.line > 0 ? c.line : type_line);
    }
  }

  if (m.width == 0 || m.height == 0) {
    m.width = 0;
    m.height = 0;
    size_from_comments(comments, m.width, m.height);
  }
  return m;
}

PdsCameraModel read_pds_camera_model(const std::string& path) {
  return parse_pds_camera_model(io::read_input_text(path), io::display_name(path));
}

// ------------------------------------------------------------------------------- building

namespace {

void check_axis(const PdsCameraModel& m, const std::string& id) {
  const PdsComponent* c = m.find(id);
  if (c == nullptr) return;
  const Eigen::Vector3d v(c->values[0], c->values[1], c->values[2]);
  if (!(v.norm() > 0.0)) {
    throw InputError("component " + id + " has zero length (it must be a unit vector)", m.file,
                     c->line);
  }
  if (!(std::abs(v.norm() - 1.0) <= CahvModel::kUnitTolerance)) {
    throw InputError(
        "component " + id + " must be a unit vector, |" + id + "| = " + io::format_double(v.norm()),
        m.file, c->line);
  }
}

void size_of(const PdsCameraModel& m, int& width, int& height) {
  if (width < 0 || height < 0) throw InputError("image size must be > 0", m.file, m.group_line);
  if (width == 0) width = m.width;
  if (height == 0) height = m.height;
  if (width == 0 || height == 0) {
    throw InputError(
        "image size unknown: the file gives no LINES / LINE_SAMPLES (or 'image W samples x H "
        "lines' header); pass width and height",
        m.file, m.group_line);
  }
}

template <typename Build>
auto build(const PdsCameraModel& m, Build&& b) -> decltype(b()) {
  check_axis(m, "A");
  check_axis(m, "O");
  try {
    return b();
  } catch (const InputError& e) {
    if (!e.file().empty()) throw;
    throw InputError(e.message(), m.file, m.group_line);
  }
}

}  // namespace

CahvModel cahv_from_pds(const PdsCameraModel& m, int width, int height) {
  if (m.model_type != "CAHV") {
    throw InputError("expected a CAHV model, the file has " + m.model_type, m.file,
                     m.model_type_line > 0 ? m.model_type_line : m.group_line);
  }
  size_of(m, width, height);
  return build(m, [&] {
    return CahvModel(width, height, m.vector("C"), m.vector("A"), m.vector("H"), m.vector("V"));
  });
}

CahvorModel cahvor_from_pds(const PdsCameraModel& m, int width, int height) {
  if (m.model_type != "CAHVOR") {
    throw InputError("expected a CAHVOR model, the file has " + m.model_type, m.file,
                     m.model_type_line > 0 ? m.model_type_line : m.group_line);
  }
  size_of(m, width, height);
  return build(m, [&] {
    return CahvorModel(width, height, m.vector("C"), m.vector("A"), m.vector("H"), m.vector("V"),
                       m.vector("O"), m.vector("R"));
  });
}

std::unique_ptr<CameraModel> camera_model_from_pds(const PdsCameraModel& m, int width, int height) {
  if (m.model_type == "CAHV") return std::make_unique<CahvModel>(cahv_from_pds(m, width, height));
  if (m.model_type == "CAHVOR") {
    return std::make_unique<CahvorModel>(cahvor_from_pds(m, width, height));
  }
  throw InputError(
      "CAHVORE is not supported (the model parses, but only CAHV and CAHVOR can be "
      "built)",
      m.file, m.model_type_line > 0 ? m.model_type_line : m.group_line);
}

}  // namespace roverkit::camera
