#include "roverkit/io/image_io.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <sstream>
#include <vector>

#include "roverkit/core/error.hpp"
#include "roverkit/core/log.hpp"
#include "roverkit/io/atomic_file.hpp"

namespace roverkit::io {

namespace {
// libpng and libjpeg print their own complaints straight to stderr, which would break the one
// error line of design.md. This runs `fn` with file descriptor 2 captured, and returns what was
// printed (without trailing newlines) so that the message can go into our error.
template <typename Fn>
std::string with_stderr_captured(Fn&& fn) {
  // While fd 2 is redirected no other thread may write to it (core/log's stderr_mutex).
  std::lock_guard<std::mutex> lock(stderr_mutex());
  std::fflush(stderr);
  std::FILE* capture = std::tmpfile();
  const int saved = capture ? ::dup(2) : -1;
  if (saved < 0) {
    if (capture) std::fclose(capture);
    fn();
    return {};
  }
  ::dup2(::fileno(capture), 2);
  struct Restore {
    int saved;
    ~Restore() {
      std::fflush(stderr);
      ::dup2(saved, 2);
      ::close(saved);
    }
  };
  {
    Restore restore{saved};
    fn();
  }
  std::string text;
  std::rewind(capture);
  char buf[256];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, capture)) > 0 && text.size() < 2048) text.append(buf, n);
  std::fclose(capture);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  for (char& c : text)
    if (c == '\n') c = ';';
  return text;
}
}  // namespace

namespace {
cv::Mat decode_image(const std::string& bytes, const std::string& name) {
  if (bytes.empty()) throw InputError("empty image file", name);
  cv::Mat img;
  std::string decoder_error;
  const std::string printed = with_stderr_captured([&] {
    try {
      const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8U,
                           const_cast<char*>(bytes.data()));
      img = cv::imdecode(buffer, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception& e) {
      decoder_error = e.msg;
    }
  });
  if (img.empty()) {
    const std::string why = !printed.empty() ? printed
                            : !decoder_error.empty() ? decoder_error
                                                     : std::string("corrupt or unsupported format");
    throw InputError("cannot decode image (" + why + ")", name);
  }
  return img;
}
}  // namespace

cv::Mat read_image(const std::string& path) {
  // Decoding from memory serves files and standard input alike, and open errors come from
  // read_input_text with a clear message.
  return decode_image(read_input_text(path), display_name(path));
}

cv::Mat read_png(const std::string& path) {
  const std::string bytes = read_input_text(path);
  static const std::string kSignature("\x89PNG\r\n\x1a\n", 8);
  if (!bytes.empty() && bytes.compare(0, kSignature.size(), kSignature) != 0)
    throw InputError("not a PNG file (no PNG signature)", display_name(path));
  return decode_image(bytes, display_name(path));
}

void write_png(const cv::Mat& image, const std::string& path) {
  if (image.empty()) throw InternalError("write_png: empty image", path);
  write_path_atomically(path, [&](const std::filesystem::path& tmp) {
    bool ok = false;
    try {
      ok = cv::imwrite(tmp.string(), image);
    } catch (const cv::Exception& e) {
      throw OutputError("cannot encode PNG (" + e.msg + ")", path);
    }
    if (!ok) throw OutputError("cannot write PNG", path);
  });
}

namespace {
bool host_is_little_endian() {
  const std::uint16_t one = 1;
  unsigned char b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

// Reads one header line (PFM headers are three lines, "Pf\n<w> <h>\n<scale>\n"), without its
// '\n' and trailing spaces or '\r'; nullopt when the input ends before a '\n'. A line longer than
// 64 bytes is not a PFM header: it is returned cut there (and then fails to parse).
std::optional<std::string> header_line(std::istream& in) {
  std::string line;
  char c;
  while (in.get(c)) {
    if (c == '\n') {
      while (!line.empty() && (line.back() == ' ' || line.back() == '\t' || line.back() == '\r'))
        line.pop_back();
      return line;
    }
    if (line.size() >= 64) return line;
    line.push_back(c);
  }
  return std::nullopt;
}

// The whitespace-separated tokens of a header line.
std::vector<std::string> tokens_of(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}
}  // namespace

cv::Mat read_pfm(std::istream& in, const std::string& file) {
  const auto line = [&](const char* what) {
    const std::optional<std::string> l = header_line(in);
    if (!l)
      throw InputError(
          std::string("truncated PFM header (the input ends in the ") + what + " line)", file);
    return *l;
  };
  const std::string magic = line("magic");
  int channels = 0;
  if (magic == "Pf") channels = 1;
  else if (magic == "PF") channels = 3;
  else throw InputError("not a PFM file (magic '" + magic.substr(0, 8) + "')", file);
  const std::vector<std::string> size = tokens_of(line("size"));
  if (size.size() != 2) {
    throw InputError("bad PFM size line: expected '<width> <height>', got " +
                         std::to_string(size.size()) + " values",
                     file);
  }
  const std::string& ws = size[0];
  const std::string& hs = size[1];
  char* end = nullptr;
  const long w = std::strtol(ws.c_str(), &end, 10);
  if (ws.empty() || *end) throw InputError("bad PFM width", file);
  const long h = std::strtol(hs.c_str(), &end, 10);
  if (hs.empty() || *end) throw InputError("bad PFM height", file);
  const std::vector<std::string> scale_tokens = tokens_of(line("scale"));
  const std::string ss = scale_tokens.size() == 1 ? scale_tokens[0] : std::string();
  const double scale = std::strtod(ss.c_str(), &end);
  if (ss.empty() || *end || !std::isfinite(scale) || scale == 0.0) {
    throw InputError("bad PFM scale", file);
  }
  if (w <= 0 || h <= 0 || w > 100000 || h > 100000) throw InputError("bad PFM size", file);
  const bool file_little = scale < 0;
  const std::size_t row_bytes = static_cast<std::size_t>(w) * static_cast<std::size_t>(channels) * 4;
  // Check the data is there before allocating: a corrupt header must not allocate gigabytes.
  // A header that ends the input leaves the stream failed (tellg() -1): no data, so truncated.
  if (!in.good()) throw InputError("truncated PFM data (nothing after the header)", file);
  const std::streampos here = in.tellg();
  if (here == std::streampos(-1)) throw InputError("cannot read PFM data (stream not seekable)", file);
  in.seekg(0, std::ios::end);
  const std::streampos stop = in.tellg();
  in.seekg(here);
  const std::uint64_t need = static_cast<std::uint64_t>(row_bytes) * static_cast<std::uint64_t>(h);
  if (stop == std::streampos(-1) || static_cast<std::uint64_t>(stop - here) < need) {
    throw InputError("truncated PFM data", file);
  }
  // Exactly the pixels: more bytes mean a wrong size line or a file with something glued on.
  if (static_cast<std::uint64_t>(stop - here) > need) {
    throw InputError("PFM has " + std::to_string(static_cast<std::uint64_t>(stop - here) - need) +
                         " bytes after the " + std::to_string(w) + "x" + std::to_string(h) +
                         " pixels (a wrong size line, or trailing garbage)",
                     file);
  }
  cv::Mat img(static_cast<int>(h), static_cast<int>(w), channels == 1 ? CV_32FC1 : CV_32FC3);
  for (long r = h - 1; r >= 0; --r) {  // rows are stored bottom-up
    char* dst = reinterpret_cast<char*>(img.ptr(static_cast<int>(r)));
    if (!in.read(dst, static_cast<std::streamsize>(row_bytes))) {
      throw InputError("truncated PFM data", file);
    }
    if (file_little != host_is_little_endian()) {
      for (std::size_t i = 0; i < row_bytes; i += 4) {
        std::swap(dst[i], dst[i + 3]);
        std::swap(dst[i + 1], dst[i + 2]);
      }
    }
  }
  return img;
}

cv::Mat read_pfm(const std::string& path) {
  std::istringstream in(read_input_text(path));
  return read_pfm(in, display_name(path));
}

void write_pfm(const cv::Mat& image, std::ostream& out) {
  if (image.type() != CV_32FC1) throw InternalError("write_pfm needs a CV_32FC1 image");
  out << "Pf\n" << image.cols << ' ' << image.rows << "\n" << (host_is_little_endian() ? "-1" : "1")
      << "\n";
  for (int r = image.rows - 1; r >= 0; --r) {
    out.write(reinterpret_cast<const char*>(image.ptr(r)),
              static_cast<std::streamsize>(image.cols) * 4);
  }
}

void write_pfm(const cv::Mat& image, const std::string& path) {
  write_binary_atomically(path, [&](std::ostream& out) { write_pfm(image, out); });
}

}  // namespace roverkit::io
