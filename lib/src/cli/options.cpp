#include "roverkit/cli/options.hpp"

#include <algorithm>
#include <boost/program_options.hpp>
#include <cctype>
#include <cmath>
#include <functional>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string_view>

#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/core/version.hpp"
#include "roverkit/io/atomic_file.hpp"
#include "roverkit/io/text_format.hpp"
#include "roverkit/io/yaml.hpp"

namespace roverkit::cli {

namespace po = boost::program_options;

namespace {

enum class Kind { kString, kDouble, kInt, kUint64, kBool };

// A bound field's value, to put a default back for a moment (OptionSet::validate).
struct Value {
  std::string s;
  double d = 0.0;
  std::int64_t i = 0;
  std::uint64_t u = 0;
  bool b = false;
};

struct Entry {
  std::string name;  // flag spelling, with '-'
  Kind kind = Kind::kString;
  void* ptr = nullptr;
  std::string help;
  std::string default_text;
  std::vector<std::string> choices;
  bool number_list = false;  // a string of comma-separated numbers
  Value default_value;
  std::string short_name;
  bool required = false;
  bool given = false;
  std::string config_file;  // where a --config file set it (empty: default or a flag)
  int config_line = 0;
};

std::string key_of(const std::string& flag) {
  std::string k = flag;
  for (char& c : k)
    if (c == '-') c = '_';
  return k;
}
std::string flag_of(const std::string& key) {
  std::string f = key;
  for (char& c : f)
    if (c == '_') c = '-';
  return f;
}

std::string value_text(const Entry& e) {
  switch (e.kind) {
    case Kind::kString: return *static_cast<std::string*>(e.ptr);
    case Kind::kDouble: return io::format_double(*static_cast<double*>(e.ptr));
    case Kind::kInt: return std::to_string(*static_cast<int*>(e.ptr));
    case Kind::kUint64: return std::to_string(*static_cast<std::uint64_t*>(e.ptr));
    case Kind::kBool: return *static_cast<bool*>(e.ptr) ? "true" : "false";
  }
  return {};
}

Value read_value(const Entry& e) {
  Value v;
  switch (e.kind) {
    case Kind::kString:
      v.s = *static_cast<std::string*>(e.ptr);
      break;
    case Kind::kDouble:
      v.d = *static_cast<double*>(e.ptr);
      break;
    case Kind::kInt:
      v.i = *static_cast<int*>(e.ptr);
      break;
    case Kind::kUint64:
      v.u = *static_cast<std::uint64_t*>(e.ptr);
      break;
    case Kind::kBool:
      v.b = *static_cast<bool*>(e.ptr);
      break;
  }
  return v;
}
void write_value(const Entry& e, const Value& v) {
  switch (e.kind) {
    case Kind::kString:
      *static_cast<std::string*>(e.ptr) = v.s;
      break;
    case Kind::kDouble:
      *static_cast<double*>(e.ptr) = v.d;
      break;
    case Kind::kInt:
      *static_cast<int*>(e.ptr) = static_cast<int>(v.i);
      break;
    case Kind::kUint64:
      *static_cast<std::uint64_t*>(e.ptr) = v.u;
      break;
    case Kind::kBool:
      *static_cast<bool*>(e.ptr) = v.b;
      break;
  }
}
bool is_default(const Entry& e) {
  const Value v = read_value(e);
  const Value& d = e.default_value;
  switch (e.kind) {
    case Kind::kString:
      return v.s == d.s;
    case Kind::kDouble:
      return v.d == d.d || (std::isnan(v.d) && std::isnan(d.d));
    case Kind::kInt:
      return v.i == d.i;
    case Kind::kUint64:
      return v.u == d.u;
    case Kind::kBool:
      return v.b == d.b;
  }
  return true;
}

const char* metavar(const Entry& e) {
  if (e.number_list) return "NUM,...";
  switch (e.kind) {
    case Kind::kString: return "TEXT";
    case Kind::kDouble: return "NUM";
    case Kind::kInt:
    case Kind::kUint64: return "INT";
    case Kind::kBool: return "";
  }
  return "";
}

// Sets the bound field from text. `where` says where the text came from, for messages; bad
// values throw `Err` (UsageError for flags, InputError for a config file's line).
template <typename Err>
void assign(Entry& e, const std::string& text, const std::string& where, const std::string& file,
            int line) {
  const std::string what = where;
  try {
    switch (e.kind) {
      case Kind::kString: {
        if (!e.choices.empty() &&
            std::find(e.choices.begin(), e.choices.end(), text) == e.choices.end()) {
          std::string list;
          for (const auto& c : e.choices) list += (list.empty() ? "" : ", ") + c;
          throw Err(what + ": '" + text + "' is not one of " + list, file, line);
        }
        if (e.number_list && !text.empty()) {
          // Every item, the empty one after a trailing comma included (getline would drop it).
          for (std::size_t begin = 0;;) {
            const std::size_t comma = text.find(',', begin);
            io::parse_double(std::string_view(text).substr(begin, comma - begin), what, "", 0);
            if (comma == std::string::npos) break;
            begin = comma + 1;
          }
        }
        *static_cast<std::string*>(e.ptr) = text;
        break;
      }
      case Kind::kDouble:
        *static_cast<double*>(e.ptr) = io::parse_double(text, what, "", 0);
        break;
      case Kind::kInt: {
        const auto v = io::parse_int(text, what, "", 0);
        if (v < INT32_MIN || v > INT32_MAX) throw Err(what + ": integer out of range", file, line);
        *static_cast<int*>(e.ptr) = static_cast<int>(v);
        break;
      }
      case Kind::kUint64: {
        const auto v = io::parse_int(text, what, "", 0);
        if (v < 0) throw Err(what + ": must not be negative", file, line);
        *static_cast<std::uint64_t*>(e.ptr) = static_cast<std::uint64_t>(v);
        break;
      }
      case Kind::kBool:
        if (text == "true" || text == "1" || text == "yes" || text == "on") {
          *static_cast<bool*>(e.ptr) = true;
        } else if (text == "false" || text == "0" || text == "no" || text == "off") {
          *static_cast<bool*>(e.ptr) = false;
        } else {
          throw Err(what + ": expected true or false, got '" + text + "'", file, line);
        }
        break;
    }
  } catch (const InputError& ie) {
    if (std::is_same<Err, InputError>::value && !ie.file().empty()) throw;
    throw Err(ie.message(), file, line);  // re-tag number errors with the right kind and place
  }
  e.given = true;
}

}  // namespace

struct OptionSet::Impl {
  std::string tool;
  std::string summary;
  std::string example;
  std::vector<Entry> entries;
  std::map<std::string, std::size_t> index;  // flag name -> entry
  bool command_line = false;                 // parse() read one (from_command_line)
  std::vector<std::string> inputs;           // options naming files the tool reads (inputs())

  Entry& add(const std::string& name, Kind kind, void* ptr, const std::string& help) {
    if (index.count(name) || name == "help" || name == "version" || name == "config" ||
        name == "quiet" || name == "verbose") {
      throw InternalError("option --" + name + " declared twice");
    }
    Entry e;
    e.name = name;
    e.kind = kind;
    e.ptr = ptr;
    e.help = help;
    index[name] = entries.size();
    entries.push_back(e);
    entries.back().default_text = value_text(entries.back());
    entries.back().default_value = read_value(entries.back());
    return entries.back();
  }
  Entry& get(const std::string& name) {
    const auto it = index.find(name);
    if (it == index.end()) throw InternalError("no option --" + name);
    return entries[it->second];
  }
  // A --config document into the bound fields (`file` names it in messages).
  void merge_config(const YAML::Node& doc, const std::string& file) {
    if (!doc.IsMap()) throw InputError("config must be a mapping of option names to values", file);
    std::set<std::string> seen;
    for (const auto& kv : doc) {
      const int line = io::yaml_line(kv.first);
      if (!kv.first.IsScalar()) throw InputError("config keys must be option names", file, line);
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) throw InputError("key '" + key + "' given twice", file, line);
      const auto it = index.find(flag_of(key));
      if (it == index.end() || key.find('-') != std::string::npos) {
        throw InputError("unknown key '" + key + "'", file, line);
      }
      if (!kv.second.IsScalar()) {
        throw InputError("key '" + key + "' needs a single value", file, io::yaml_line(kv.second));
      }
      Entry& entry = entries[it->second];
      assign<InputError>(entry, kv.second.Scalar(), "key '" + key + "'", file,
                         io::yaml_line(kv.second));
      entry.config_file = file;
      entry.config_line = io::yaml_line(kv.second);
    }
  }
};

OptionSet::OptionSet(std::string tool, std::string summary) : impl_(std::make_unique<Impl>()) {
  impl_->tool = std::move(tool);
  impl_->summary = std::move(summary);
}
OptionSet::~OptionSet() = default;

void OptionSet::add(const std::string& n, std::string* v, const std::string& h) { impl_->add(n, Kind::kString, v, h); }
void OptionSet::add(const std::string& n, double* v, const std::string& h) { impl_->add(n, Kind::kDouble, v, h); }
void OptionSet::add(const std::string& n, int* v, const std::string& h) { impl_->add(n, Kind::kInt, v, h); }
void OptionSet::add(const std::string& n, std::uint64_t* v, const std::string& h) { impl_->add(n, Kind::kUint64, v, h); }
void OptionSet::add(const std::string& n, bool* v, const std::string& h) { impl_->add(n, Kind::kBool, v, h); }

void OptionSet::add_choice(const std::string& name, std::string* value,
                           std::vector<std::string> choices, const std::string& help) {
  impl_->add(name, Kind::kString, value, help).choices = std::move(choices);
}

void OptionSet::add_number_list(const std::string& name, std::string* value,
                                const std::string& help) {
  impl_->add(name, Kind::kString, value, help).number_list = true;
}

void OptionSet::require(const std::string& name) { impl_->get(name).required = true; }
void OptionSet::inputs(const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    if (impl_->get(name).kind != Kind::kString)
      throw InternalError("--" + name + " is not a path option");
    impl_->inputs.push_back(name);
  }
}
void OptionSet::alias(const std::string& s, const std::string& name) { impl_->get(name).short_name = s; }
void OptionSet::set_example(const std::string& example) { impl_->example = example; }
const std::string& OptionSet::tool() const { return impl_->tool; }

bool OptionSet::given(const std::string& name) const {
  const auto it = impl_->index.find(name);
  return it != impl_->index.end() && impl_->entries[it->second].given;
}

std::string OptionSet::help_text() const {
  std::ostringstream s;
  s << "usage: " << impl_->tool << " [options]\n" << impl_->summary << "\n\nOptions:\n";
  const auto line = [&](const std::string& flags, const std::string& text) {
    s << "  " << flags;
    if (flags.size() < 30) s << std::string(30 - flags.size(), ' ');
    else s << "\n" << std::string(32, ' ');
    s << text << '\n';
  };
  for (const Entry& e : impl_->entries) {
    std::string flags = e.short_name.empty() ? "    " : "-" + e.short_name + ", ";
    flags += "--" + e.name;
    if (e.kind != Kind::kBool) flags += std::string(" ") + metavar(e);
    std::string text = e.help;
    if (!e.choices.empty()) {
      text += " {";
      for (std::size_t i = 0; i < e.choices.size(); ++i) text += (i ? "|" : "") + e.choices[i];
      text += "}";
    }
    if (e.required) text += " (required)";
    else if (e.kind == Kind::kBool) text += e.default_text == "true" ? " (default: on)" : "";
    else if (!e.default_text.empty()) text += " (default: " + e.default_text + ")";
    line(flags, text);
  }
  s << "\nCommon options:\n";
  line("    --config FILE", "read options from a YAML file (keys: option names with '_'); "
                          "flags override it");
  line("-q, --quiet", "only errors on stderr");
  line("-v, --verbose", "more detail on stderr");
  line("-h, --help", "this help");
  line("    --version", "print the version");
  s << "\n'-' as a file name means standard input or output.\n"
       "Exit codes: 0 success, 1 computation failed, 2 bad usage or bad input.\n";
  if (!impl_->example.empty()) s << "\nExample:\n  " << impl_->example << '\n';
  return s.str();
}

bool OptionSet::parse(int argc, char** argv) {
  po::options_description desc;
  desc.add_options()("help,h", "")("version", "")("config", po::value<std::string>(), "")(
      "quiet,q", "")("verbose,v", "");
  for (const Entry& e : impl_->entries) {
    const std::string spec = e.short_name.empty() ? e.name : e.name + "," + e.short_name;
    if (e.kind == Kind::kBool) {
      desc.add_options()(spec.c_str(), po::value<std::string>()->implicit_value("true"), "");
    } else {
      desc.add_options()(spec.c_str(), po::value<std::string>(), "");
    }
  }
  po::variables_map vm;
  try {
    const int style = po::command_line_style::default_style &
                      ~po::command_line_style::allow_guessing;
    // An empty positional description makes stray words an error instead of being ignored.
    const po::positional_options_description no_positionals;
    po::store(po::command_line_parser(argc, argv)
                  .options(desc)
                  .positional(no_positionals)
                  .style(style)
                  .run(),
              vm);
  } catch (const po::error& e) {
    throw UsageError(e.what());
  }
  if (vm.count("help")) {
    std::cout << help_text();
    return false;
  }
  if (vm.count("version")) {
    std::cout << impl_->tool << " (roverkit) " << version_string() << '\n';
    return false;
  }
  // Flags only (not config keys), so this conflict is always the command line's.
  if (vm.count("quiet") && vm.count("verbose")) throw UsageError("--quiet and --verbose conflict");
  if (vm.count("quiet")) set_log_level(LogLevel::kQuiet);
  if (vm.count("verbose")) set_log_level(LogLevel::kInfo);

  if (vm.count("config")) {
    const std::string path = vm["config"].as<std::string>();
    impl_->merge_config(io::load_yaml_file(path), io::display_name(path));
  }
  for (Entry& e : impl_->entries) {
    if (vm.count(e.name)) {
      assign<UsageError>(e, vm[e.name].as<std::string>(), "option --" + e.name, "", 0);
      e.config_file.clear();  // the flag overrides the config
      e.config_line = 0;
    }
  }
  for (const Entry& e : impl_->entries) {
    if (e.required && !e.given) throw UsageError("missing required option --" + e.name);
  }
  // Standard input is read once: at most one input may be `-`.
  std::vector<std::string> from_stdin;
  for (const std::string& name : impl_->inputs)
    if (io::is_stdio(*static_cast<const std::string*>(impl_->get(name).ptr)))
      from_stdin.push_back(name);
  if (from_stdin.size() > 1) {
    std::string list;
    for (std::size_t k = 0; k < from_stdin.size(); ++k)
      list += (k == 0 ? "--" : k + 1 == from_stdin.size() ? " and --" : ", --") + from_stdin[k];
    conflict("only one of " + list + " can be standard input", from_stdin);
  }
  impl_->command_line = true;
  return true;
}

void OptionSet::check_config(const std::string& text, const std::string& file,
                             const std::function<void()>& check_values) {
  impl_->merge_config(io::load_yaml_document(text, file), file);  // as --config reads a file
  impl_->command_line = false;
  try {
    check_values();
  } catch (const UsageError& e) {
    throw InputError(e.message(), e.file().empty() ? file : e.file(), e.line());
  }
}

bool OptionSet::from_command_line() const { return impl_->command_line; }

namespace {

// The field a check() message starts with ("voxel_m must be >= 0" -> "voxel_m"); empty when it
// starts otherwise ("'p2' must be ...", "refinement window must be odd").
std::string leading_field(const std::string& message) {
  std::size_t n = 0;
  while (n < message.size() &&
         (std::isalnum(static_cast<unsigned char>(message[n])) || message[n] == '_'))
    ++n;
  if (n == 0 || n == message.size() || (message[n] != ' ' && message[n] != ':')) return {};
  return message.substr(0, n);
}

// True when a field is option `key`'s storage by name: the key itself, or the key with a unit
// suffix (voxel_m for voxel, registration_sigma_yaw_rad for registration_sigma_yaw).
bool field_names_key(const std::string& field, const std::string& key) {
  if (field == key) return true;
  for (const char* unit : {"_m", "_rad", "_deg", "_px", "_s"}) {
    if (field == key + unit) return true;
  }
  return false;
}

// The error of a failed check, reworded to name the option `e` as the user gave it: the flag, or
// the config key with its file and line.
[[noreturn]] void throw_about(const Entry& e, const InputError& error) {
  const std::string& message = error.message();
  const bool from_config = !e.config_file.empty();
  const std::string name = from_config ? key_of(e.name) : "--" + e.name;
  const std::string field = leading_field(message);
  // "voxel_m must be >= 0" -> "--voxel must be >= 0"; a message about another field, or none,
  // keeps its words after the option's name: "--min-valid-disparity: min_disparity_px must ...".
  const std::string text = !field.empty() && field_names_key(field, key_of(e.name))
                               ? name + message.substr(field.size())
                               : name + ": " + message;
  if (from_config) throw InputError(text, e.config_file, e.config_line);
  throw UsageError(text);
}

bool is_name_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
}

// `text` with every whole-word `token` ("--init", not the start of "--init-xyzrpy") replaced.
std::string replace_token(const std::string& text, const std::string& token,
                          const std::string& by) {
  std::string out;
  std::size_t from = 0;
  for (std::size_t pos = text.find(token); pos != std::string::npos;
       pos = text.find(token, pos + 1)) {
    const std::size_t end = pos + token.size();
    if ((pos > 0 && is_name_char(text[pos - 1])) || (end < text.size() && is_name_char(text[end])))
      continue;
    out += text.substr(from, pos - from) + by;
    from = end;
  }
  return out + text.substr(from);
}

}  // namespace

void OptionSet::conflict(const std::string& text, const std::vector<std::string>& names) const {
  // The options a --config file set, by line (a flag clears an entry's config_file).
  std::vector<const Entry*> from_config;
  for (const std::string& name : names) {
    const Entry& e = impl_->get(name);
    if (!e.config_file.empty() &&
        std::find(from_config.begin(), from_config.end(), &e) == from_config.end())
      from_config.push_back(&e);
  }
  if (from_config.empty()) throw UsageError(text);
  std::sort(from_config.begin(), from_config.end(),
            [](const Entry* a, const Entry* b) { return a->config_line < b->config_line; });
  std::string what = text;
  std::string earlier;  // "resume at line 2": the keys before the one the error points at
  for (const Entry* e : from_config) {
    const std::string key = key_of(e->name);
    what = replace_token(what, "--" + e->name, key);
    if (!e->short_name.empty()) what = replace_token(what, "-" + e->short_name, key);
    if (e != from_config.back())
      earlier += (earlier.empty() ? "" : ", ") + key + " at line " + std::to_string(e->config_line);
  }
  if (!earlier.empty()) what += " (" + earlier + ")";
  throw InputError(what, from_config.back()->config_file, from_config.back()->config_line);
}

void OptionSet::validate(const std::function<void()>& check) const {
  try {
    check();
  } catch (const InputError& error) {
    if (!error.file().empty()) throw;  // about a file, not about an option's value
    // The option whose storage the failure is about: with its default put back, the check passes
    // or fails otherwise. Options left at their default cannot be it.
    for (const Entry& e : impl_->entries) {
      if (is_default(e)) continue;
      const Value given = read_value(e);
      write_value(e, e.default_value);
      bool same = false;
      try {
        check();
      } catch (const InputError& again) {
        same = again.message() == error.message();
      } catch (...) {  // another kind of failure: the value matters too
      }
      write_value(e, given);
      if (!same) throw_about(e, error);
    }
    throw;
  }
}

void OptionSet::rethrow_from_config(const InputError& error) const {
  const std::string field = leading_field(error.message());
  for (const Entry& e : impl_->entries) {
    if (!field.empty() && field_names_key(field, key_of(e.name))) throw_about(e, error);
  }
  throw error;
}

std::string OptionSet::resolved_yaml() const {
  YAML::Emitter out;
  io::configure_emitter(out);
  out << YAML::BeginMap;
  for (const Entry& e : impl_->entries) {
    out << YAML::Key << key_of(e.name) << YAML::Value;
    switch (e.kind) {
      case Kind::kString: out << YAML::DoubleQuoted << *static_cast<std::string*>(e.ptr); break;
      case Kind::kBool: out << *static_cast<bool*>(e.ptr); break;
      default: out << value_text(e); break;
    }
  }
  out << YAML::EndMap;
  return kResolvedConfigLine + impl_->tool + " " + version_string() + " (replay with --config)\n" +
         out.c_str() + "\n";
}

std::filesystem::path resolved_config_path(const std::string& output_path) {
  return std::filesystem::path(output_path + ".config.yaml");
}

void OptionSet::write_resolved_config(const std::string& output_path) const {
  if (output_path.empty() || io::is_special_output(output_path)) return;
  const std::string text = resolved_yaml();
  io::write_text_atomically(resolved_config_path(output_path),
                            [&](std::ostream& out) { out << text; });
}

void OptionSet::check_not_an_input(const std::string& output_path,
                                   const std::vector<io::NamedPath>& extra_inputs) const {
  std::vector<io::NamedPath> read = extra_inputs;
  for (const std::string& name : impl_->inputs) {
    const Entry& e = impl_->get(name);
    const std::string& path = *static_cast<const std::string*>(e.ptr);
    read.push_back({path, e.config_file.empty() ? "--" + e.name : key_of(e.name)});
  }
  io::check_not_an_input(output_path, read);
}

void OptionSet::check_output(const std::string& output_path,
                             const std::vector<io::NamedPath>& extra_inputs) const {
  if (output_path.empty()) return;
  io::check_output_path(output_path);
  check_not_an_input(output_path, extra_inputs);
  if (!io::is_special_output(output_path)) {
    const std::string config = resolved_config_path(output_path).string();
    io::check_output_path(config);
    check_not_an_input(config, extra_inputs);
  }
}

void OptionSet::check_second_output(const std::string& name, const std::string& path,
                                    const std::string& main_output) const {
  if (path.empty()) return;
  io::check_output_path(path);
  check_not_an_input(path);
  if (!io::is_special_output(main_output) &&
      (io::same_file(path, main_output) ||
       io::same_file(path, resolved_config_path(main_output).string()))) {
    throw UsageError("--" + name + " names the same file as -o or its resolved config", path);
  }
}

}  // namespace roverkit::cli
