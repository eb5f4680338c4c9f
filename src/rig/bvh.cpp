// BVH reading and writing. The reader takes the whole file as one buffer and scans it by hand:
// keywords and names as string_views into the buffer, numbers with std::from_chars, line
// numbers counted as it goes, the hierarchy with an explicit stack (no recursion, so any
// nesting depth is fine). See docs/BVH.md for what it accepts and refuses.
#include "rig/bvh.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <system_error>

#include "core/error.hpp"
#include "core/fileio.hpp"
#include "core/limits.hpp"

namespace anyrig {
namespace {

inline bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }
inline bool is_eol(char c) { return c == '\n' || c == '\r'; }
inline bool is_space(char c) { return is_blank(c) || is_eol(c); }

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    char x = a[i], y = b[i];
    if (x >= 'a' && x <= 'z') x = static_cast<char>(x - 32);
    if (y >= 'a' && y <= 'z') y = static_cast<char>(y - 32);
    if (x != y) return false;
  }
  return true;
}

/// A token as it may appear in a message: quoted, at most 40 characters, unprintable bytes as '?'.
std::string show(std::string_view t) {
  std::string s = "'";
  std::size_t n = std::min<std::size_t>(t.size(), 40);
  for (std::size_t i = 0; i < n; ++i) {
    unsigned char c = static_cast<unsigned char>(t[i]);
    s.push_back(c >= 32 && c < 127 ? static_cast<char>(c) : '?');
  }
  if (t.size() > n) s += "...";
  s += "'";
  return s;
}

class Parser {
 public:
  Parser(std::string_view text, const std::string& source)
      : p_(text.data()), end_(text.data() + text.size()), source_(source) {}

  BvhFile parse() {
    BvhFile out;
    out.source = source_;
    if (end_ - p_ >= 3 && std::memcmp(p_, "\xEF\xBB\xBF", 3) == 0) p_ += 3;  // UTF-8 BOM
    check_text();
    std::string_view tok = token();
    if (tok.empty()) fail(0, "empty file: no HIERARCHY");
    if (!iequals(tok, "HIERARCHY")) fail(tok_line_, "not a BVH file: expected HIERARCHY, found " + show(tok));
    parse_hierarchy(out.skeleton);
    parse_motion(out.skeleton, out.motion);
    out.skeleton.index_topology();
    return out;
  }

 private:
  const char* p_;
  const char* end_;
  const std::string& source_;
  long line_ = 1;      // line of p_
  long tok_line_ = 1;  // line of the last token returned

  [[noreturn]] void fail(long line, const std::string& what) const { throw InputError(source_, line, what); }

  /// Binary data (NUL bytes) is refused up front; it would otherwise give confusing messages.
  void check_text() const {
    const void* nul = std::memchr(p_, '\0', static_cast<std::size_t>(end_ - p_));
    if (nul) {
      long line = 1;
      for (const char* q = p_; q < static_cast<const char*>(nul); ++q)
        if (*q == '\n' || (*q == '\r' && (q + 1 == end_ || q[1] != '\n'))) ++line;
      fail(line, "not a BVH file: binary data (NUL byte at offset " +
                     std::to_string(static_cast<const char*>(nul) - p_) + ")");
    }
  }

  /// Steps over one line ending (LF, CRLF or CR) at p_.
  void eat_eol() {
    if (*p_ == '\r') {
      ++p_;
      if (p_ < end_ && *p_ == '\n') ++p_;
    } else {
      ++p_;
    }
    ++line_;
  }

  void skip_space() {
    while (p_ < end_) {
      char c = *p_;
      if (is_blank(c)) ++p_;
      else if (is_eol(c)) eat_eol();
      else break;
    }
  }

  /// Next token: '{' or '}' alone, or a run of characters up to white space or a brace.
  /// Empty at end of input.
  std::string_view token() {
    skip_space();
    tok_line_ = line_;
    if (p_ >= end_) return {};
    const char* b = p_;
    if (*p_ == '{' || *p_ == '}') {
      ++p_;
      return {b, 1};
    }
    while (p_ < end_ && !is_space(*p_) && *p_ != '{' && *p_ != '}') ++p_;
    return {b, static_cast<std::size_t>(p_ - b)};
  }

  /// The rest of the current line up to a brace or the line end, trimmed (joint names).
  std::string_view rest_of_line() {
    while (p_ < end_ && is_blank(*p_)) ++p_;
    const char* b = p_;
    while (p_ < end_ && !is_eol(*p_) && *p_ != '{' && *p_ != '}') ++p_;
    const char* e = p_;
    while (e > b && is_blank(e[-1])) --e;
    return {b, static_cast<std::size_t>(e - b)};
  }

  double number(std::string_view tok, const char* what) {
    if (tok.empty()) fail(tok_line_, std::string("unexpected end of file: expected ") + what);
    double v;
    const char* b = tok.data();
    const char* e = b + tok.size();
    if (*b == '+' && e - b > 1 && b[1] != '-' && b[1] != '+') ++b;
    auto r = std::from_chars(b, e, v);
    if (r.ec == std::errc::result_out_of_range && r.ptr == e) v = slow_number(b, e);
    else if (r.ec != std::errc() || r.ptr != e)
      fail(tok_line_, std::string("expected ") + what + ", found " + show(tok));
    if (!std::isfinite(v)) fail(tok_line_, std::string(what) + " " + show(tok) + " is not a finite number");
    return v;
  }

  /// Out-of-range numbers: underflow reads as the nearest double (0 or subnormal), overflow as
  /// infinity (refused by the caller).
  static double slow_number(const char* b, const char* e) {
    std::string s(b, e);
    return std::strtod(s.c_str(), nullptr);
  }

  long long integer(std::string_view tok, const char* what) {
    if (tok.empty()) fail(tok_line_, std::string("unexpected end of file: expected ") + what);
    const char* b = tok.data();
    const char* e = b + tok.size();
    if (*b == '+' && e - b > 1) ++b;
    long long v = 0;
    auto r = std::from_chars(b, e, v);
    if (r.ec == std::errc::result_out_of_range) fail(tok_line_, std::string(what) + " " + show(tok) + " is too large");
    if (r.ec != std::errc() || r.ptr != e)
      fail(tok_line_, std::string("expected ") + what + " (a whole number), found " + show(tok));
    return v;
  }

  static bool channel_from(std::string_view t, ChannelType& c) {
    static const char* names[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
    for (int i = 0; i < 6; ++i)
      if (iequals(t, names[i])) {
        c = static_cast<ChannelType>(i);
        return true;
      }
    return false;
  }

  /// The '{' after a joint (named `joint`) or, with `joint` empty, after End Site.
  void expect_open(std::string_view joint) {
    std::string_view t = token();
    if (t != "{")
      fail(tok_line_, "expected '{' after " + (joint.empty() ? std::string("End Site") : "joint " + show(joint)) +
                          ", found " + (t.empty() ? std::string("end of file") : show(t)));
  }

  Vec3 offset() {
    Vec3 v;
    for (int k = 0; k < 3; ++k) v[k] = number(token(), "OFFSET value");
    return v;
  }

  void parse_hierarchy(Skeleton& sk) {
    std::string_view t = token();
    if (t.empty()) fail(tok_line_, "no joints: the HIERARCHY has no ROOT");
    if (!iequals(t, "ROOT")) fail(tok_line_, "expected ROOT, found " + show(t));
    std::vector<int> stack;
    int channel = 0;
    auto open_joint = [&](int parent) {
      long line = tok_line_;
      std::string_view name = rest_of_line();
      if (name.empty()) fail(line, std::string(parent < 0 ? "ROOT" : "JOINT") + " without a name");
      int idx = sk.size();
      if (idx >= limits::kMaxJoints)
        fail(line, "more than " + std::to_string(limits::kMaxJoints) + " joints: anyrig reads rigs of at most " +
                       std::to_string(limits::kMaxJoints) + " (docs/LIMITS.md)");
      Joint j;
      j.name.assign(name);
      j.parent = parent;
      sk.joints.push_back(std::move(j));
      if (parent >= 0) sk.joints[parent].children.push_back(idx);
      expect_open(name);
      stack.push_back(idx);
    };
    open_joint(-1);
    while (!stack.empty()) {
      Joint* jp = &sk.joints[stack.back()];
      t = token();
      if (t.empty()) fail(line_, "unexpected end of file inside joint " + show(jp->name) + " (missing '}')");
      if (t == "}") {
        stack.pop_back();
      } else if (iequals(t, "OFFSET")) {
        jp->offset = offset();
      } else if (iequals(t, "CHANNELS")) {
        long line = tok_line_;
        if (!jp->channels.empty()) fail(line, "second CHANNELS line in joint " + show(jp->name));
        long long n = integer(token(), "channel count");
        if (n < 0) fail(line, "negative channel count " + std::to_string(n));
        if (n > static_cast<long long>(end_ - p_) / 2 + 1)
          fail(line, "channel count " + std::to_string(n) + " is more than the file can hold");
        jp->channels.reserve(static_cast<std::size_t>(std::min<long long>(n, 6)));
        for (long long i = 0; i < n; ++i) {
          std::string_view c = token();
          ChannelType ct;
          if (!channel_from(c, ct))
            fail(tok_line_, "CHANNELS " + std::to_string(n) + " of joint " + show(jp->name) +
                                ": expected a channel name (Xposition ... Zrotation), found " +
                                (c.empty() ? std::string("end of file") : show(c)));
          for (ChannelType seen : jp->channels)
            if (seen == ct)
              fail(tok_line_, "CHANNELS of joint " + show(jp->name) + " repeats " + channel_name(ct) +
                                  ": a joint has at most one channel per axis (3 positions, 3 rotations)");
          jp->channels.push_back(ct);
        }
        if (channel > std::numeric_limits<int>::max() - static_cast<int>(n)) fail(line, "too many channels");
        channel += static_cast<int>(n);
      } else if (iequals(t, "JOINT")) {
        open_joint(stack.back());
      } else if (iequals(t, "End")) {
        long line = tok_line_;
        std::string_view rest = rest_of_line();
        if (rest.size() < 4 || !iequals(rest.substr(0, 4), "Site") || (rest.size() > 4 && !is_blank(rest[4])))
          fail(line, "expected 'End Site', found 'End " + show(rest).substr(1));
        rest.remove_prefix(4);
        while (!rest.empty() && is_blank(rest.front())) rest.remove_prefix(1);
        if (jp->has_end_site) fail(line, "second End Site in joint " + show(jp->name));
        expect_open({});
        jp->has_end_site = true;
        jp->end_site_name.assign(rest);
        for (;;) {
          std::string_view u = token();
          if (u == "}") break;
          if (iequals(u, "OFFSET")) {
            jp->end_site = offset();
          } else {
            fail(tok_line_, "in End Site of joint " + show(jp->name) + ": expected OFFSET or '}', found " +
                                (u.empty() ? std::string("end of file") : show(u)));
          }
        }
      } else if (iequals(t, "ROOT")) {
        fail(tok_line_, "ROOT inside joint " + show(jp->name) + " (missing '}'?)");
      } else {
        fail(tok_line_, "unexpected " + show(t) + " in joint " + show(jp->name) +
                            "; expected OFFSET, CHANNELS, JOINT, End Site or '}'");
      }
    }
    // first_channel of joints without channels: where their channels would start.
    int c = 0;
    for (Joint& j : sk.joints) {
      j.first_channel = c;
      c += static_cast<int>(j.channels.size());
    }
  }

  void parse_motion(const Skeleton& sk, Motion& m) {
    m.channels = sk.channel_count();
    m.frames = 0;
    m.frame_time = 1.0 / 30.0;
    std::string_view t = token();
    if (t.empty()) return;  // a rig alone
    if (iequals(t, "ROOT")) {
      long line = tok_line_;
      std::string_view name = rest_of_line();
      fail(line, "second ROOT " + show(name) + " at line " + std::to_string(line) +
                     ": anyrig reads one skeleton per file");
    }
    if (!iequals(t, "MOTION")) fail(tok_line_, "expected MOTION after the hierarchy, found " + show(t));

    // Frames: N
    t = token();
    long frames_line = tok_line_;
    std::string_view count;  // "Frames:120" without a space is fine too
    if (iequals(t, "Frames")) {
      t = token();
      if (t.size() > 1 && t[0] == ':') count = t.substr(1);
      else if (t != ":") fail(tok_line_, "expected ':' after Frames, found " + show(t));
    } else if (t.size() > 7 && iequals(t.substr(0, 7), "Frames:")) {
      count = t.substr(7);
    } else if (!iequals(t, "Frames:")) {
      fail(tok_line_, "expected 'Frames:', found " + (t.empty() ? std::string("end of file") : show(t)));
    }
    long long frames = integer(count.empty() ? token() : count, "frame count");
    if (frames < 0) fail(frames_line, "negative frame count " + std::to_string(frames));
    if (frames > std::numeric_limits<int>::max()) fail(frames_line, "Frames: " + std::to_string(frames) + " is too large");

    // Frame Time: t
    t = token();
    if (t.empty() && frames == 0) return;
    long ft_line = tok_line_;
    if (!iequals(t, "Frame")) fail(tok_line_, "expected 'Frame Time:', found " + (t.empty() ? std::string("end of file") : show(t)));
    t = token();
    std::string_view time;
    if (iequals(t, "Time")) {
      t = token();
      if (t.size() > 1 && t[0] == ':') time = t.substr(1);
      else if (t != ":") fail(tok_line_, "expected ':' after Frame Time, found " + show(t));
    } else if (t.size() > 5 && iequals(t.substr(0, 5), "Time:")) {
      time = t.substr(5);
    } else if (!iequals(t, "Time:")) {
      fail(tok_line_, "expected 'Frame Time:', found 'Frame " + show(t).substr(1));
    }
    std::string_view ft_tok = time.empty() ? token() : time;
    double ft = number(ft_tok, "frame time");
    if (!(ft > 0)) fail(ft_line, "Frame Time " + show(ft_tok) + " must be positive");
    if (ft < limits::kMinFrameTime || ft > limits::kMaxFrameTime)
      fail(ft_line, "Frame Time " + show(ft_tok) + " is outside [1e-06, 3600] seconds (docs/LIMITS.md)");
    m.frame_time = ft;

    // Skip the rest of the Frame Time line; frame lines start on the next one.
    while (p_ < end_ && is_blank(*p_)) ++p_;
    if (p_ < end_ && !is_eol(*p_)) fail(line_, "unexpected " + show(token()) + " after Frame Time");

    const long long nch = m.channels;
    if (nch == 0) {
      // No channels: frame lines carry nothing; anything but white space is an error.
      skip_space();
      if (p_ < end_) fail(line_, "the skeleton has no channels, but the motion has " + show(token()));
      m.frames = static_cast<int>(frames);
      return;
    }
    const long long remaining = end_ - p_;
    if (frames > (remaining / 2 + 1) / nch) {
      // The rest of the file cannot hold that many numbers: say how many lines it does have
      // (without allocating anything for the declared count).
      long long lines = 0;
      for (const char* q = p_; q < end_;) {
        while (q < end_ && is_space(*q)) ++q;
        if (q >= end_) break;
        ++lines;
        while (q < end_ && !is_eol(*q)) ++q;
      }
      fail(frames_line, "Frames: " + std::to_string(frames) + " but the file ends after " + std::to_string(lines) +
                            " motion lines (" + std::to_string(remaining) + " bytes cannot hold " +
                            std::to_string(frames) + " x " + std::to_string(nch) + " numbers)");
    }
    m.values.resize(static_cast<std::size_t>(frames * nch));
    double* out = m.values.data();
    for (long long f = 0; f < frames; ++f) {
      skip_space();
      if (p_ >= end_)
        fail(frames_line, "Frames: " + std::to_string(frames) + " but the file ends after " + std::to_string(f) +
                              " motion lines (at line " + std::to_string(line_) + ")");
      read_frame_line(out + f * nch, nch, f);
    }
    skip_space();
    if (p_ < end_)
      fail(line_, "more motion lines than Frames: " + std::to_string(frames) + " declares (found " + show(token()) + ")");
    m.frames = static_cast<int>(frames);
  }

  /// One line of `n` numbers into dst. p_ is at the first non-space character of the line.
  void read_frame_line(double* dst, long long n, long long frame) {
    const char* p = p_;
    const char* const end = end_;
    long long k = 0;
    for (;;) {
      while (p < end && (*p == ' ' || *p == '\t')) ++p;
      if (p >= end || *p == '\n' || *p == '\r') break;
      if (k == n) {
        // Too many: count them all for the message.
        long long extra = 0;
        while (p < end && !is_eol(*p)) {
          while (p < end && is_blank(*p)) ++p;
          if (p >= end || is_eol(*p)) break;
          ++extra;
          while (p < end && !is_space(*p)) ++p;
        }
        fail(line_, "motion line (frame " + std::to_string(frame + 1) + ") has " + std::to_string(n + extra) +
                        " numbers, expected " + std::to_string(n));
      }
      const char* b = p;
      if (*p == '+' && p + 1 < end && p[1] != '-' && p[1] != '+') ++p;
      double v;
      auto r = std::from_chars(p, end, v);
      if (r.ec != std::errc()) {
        const char* e = b;
        while (e < end && !is_space(*e)) ++e;
        if (r.ec == std::errc::result_out_of_range && r.ptr == e) {
          v = slow_number(p, e);
        } else {
          bad_token(b, frame, k);
        }
      } else if (r.ptr < end && !is_space(*r.ptr)) {
        bad_token(b, frame, k);
      }
      if (!std::isfinite(v)) {
        const char* e = b;
        while (e < end && !is_space(*e)) ++e;
        fail(line_, "motion value " + show({b, static_cast<std::size_t>(e - b)}) + " (frame " +
                        std::to_string(frame + 1) + ", channel " + std::to_string(k + 1) + ") is not a finite number");
      }
      dst[k++] = v;
      p = r.ptr;
      if (r.ec != std::errc()) {  // slow path: step over the token
        while (p < end && !is_space(*p)) ++p;
      }
    }
    if (k < n)
      fail(line_, "motion line (frame " + std::to_string(frame + 1) + ") has " + std::to_string(k) +
                      " numbers, expected " + std::to_string(n));
    p_ = p;
  }

  [[noreturn]] void bad_token(const char* b, long long frame, long long k) const {
    const char* e = b;
    while (e < end_ && !is_space(*e)) ++e;
    fail(line_, "motion line (frame " + std::to_string(frame + 1) + ", channel " + std::to_string(k + 1) +
                    "): expected a number, found " + show({b, static_cast<std::size_t>(e - b)}));
  }
};

// ---- writing ----

void put_number(std::string& out, double v) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

void put_indent(std::string& out, int depth) {
  // Indentation is cosmetic; it stops growing at 64 levels so that very deep rigs do not
  // produce quadratic output.
  out.append(static_cast<std::size_t>(std::min(depth, 64)), '\t');
}

void check_finite(const Vec3& v, const std::string& what) {
  if (!v.allFinite()) throw InputError("BVH output", 0, what + " is not finite");
}

}  // namespace

BvhFile parse_bvh(std::string_view text, const std::string& source) { return Parser(text, source).parse(); }

BvhFile read_bvh(const std::filesystem::path& path) {
  std::string text = read_file(path);
  return parse_bvh(text, path.string());
}

std::string format_bvh(const Skeleton& sk, const Motion& m) {
  if (sk.joints.empty()) throw InputError("BVH output", 0, "the skeleton has no joints");
  const int nch = sk.channel_count();
  if (m.channels != nch)
    throw InputError("BVH output", 0, "motion has " + std::to_string(m.channels) + " channels, the skeleton " +
                                          std::to_string(nch));
  if (m.frames < 0 || m.values.size() != static_cast<std::size_t>(m.frames) * static_cast<std::size_t>(nch))
    throw InputError("BVH output", 0, "motion holds " + std::to_string(m.values.size()) + " values, expected " +
                                          std::to_string(m.frames) + " x " + std::to_string(nch));
  if (!(m.frame_time > 0) || !std::isfinite(m.frame_time))
    throw InputError("BVH output", 0, "frame time must be positive");
  for (std::size_t i = 0; i < m.values.size(); ++i)
    if (!std::isfinite(m.values[i]))
      throw InputError("BVH output", 0, "motion value at frame " + std::to_string(i / nch + 1) + ", channel " +
                                            std::to_string(i % nch + 1) + " is not finite");
  for (int i = 0; i < sk.size(); ++i) {
    const Joint& j = sk.joints[i];
    if (j.name.empty() || j.name.find_first_of("\r\n{}") != std::string::npos)
      throw InputError("BVH output", 0, "joint " + std::to_string(i) + " has a name BVH cannot hold: " + show(j.name));
    if (j.end_site_name.find_first_of("\r\n{}") != std::string::npos)
      throw InputError("BVH output", 0, "End Site name of joint " + show(j.name) + " cannot be written");
    check_finite(j.offset, "OFFSET of joint '" + j.name + "'");
    if (j.has_end_site) check_finite(j.end_site, "End Site of joint '" + j.name + "'");
    if ((i == 0) != (j.parent < 0) || j.parent >= i)
      throw InputError("BVH output", 0, "joint " + show(j.name) + " is not in depth-first order");
  }

  std::string out;
  out.reserve(static_cast<std::size_t>(sk.size()) * 96 + m.values.size() * 12 + 64);
  out += "HIERARCHY\n";
  auto write_open = [&](int j, int depth) {
    const Joint& jt = sk.joints[j];
    put_indent(out, depth);
    out += depth == 0 ? "ROOT " : "JOINT ";
    out += jt.name;
    out += '\n';
    put_indent(out, depth);
    out += "{\n";
    put_indent(out, depth + 1);
    out += "OFFSET ";
    for (int k = 0; k < 3; ++k) {
      if (k) out += ' ';
      put_number(out, jt.offset[k]);
    }
    out += '\n';
    put_indent(out, depth + 1);
    out += "CHANNELS ";
    out += std::to_string(jt.channels.size());
    for (ChannelType c : jt.channels) {
      out += ' ';
      out += channel_name(c);
    }
    out += '\n';
  };
  auto write_close = [&](int j, int depth) {
    const Joint& jt = sk.joints[j];
    if (jt.has_end_site) {
      put_indent(out, depth + 1);
      out += "End Site";
      if (!jt.end_site_name.empty()) {
        out += ' ';
        out += jt.end_site_name;
      }
      out += '\n';
      put_indent(out, depth + 1);
      out += "{\n";
      put_indent(out, depth + 2);
      out += "OFFSET ";
      for (int k = 0; k < 3; ++k) {
        if (k) out += ' ';
        put_number(out, jt.end_site[k]);
      }
      out += '\n';
      put_indent(out, depth + 1);
      out += "}\n";
    }
    put_indent(out, depth);
    out += "}\n";
  };
  // Depth-first with an explicit stack of (joint, next child).
  std::vector<std::pair<int, std::size_t>> stack;
  stack.emplace_back(0, 0);
  write_open(0, 0);
  while (!stack.empty()) {
    auto& [j, next] = stack.back();
    const Joint& jt = sk.joints[j];
    if (next < jt.children.size()) {
      int c = jt.children[next++];
      if (c <= j || c >= sk.size() || sk.joints[c].parent != j)
        throw InputError("BVH output", 0, "joint " + show(jt.name) + " has an invalid child index");
      int depth = static_cast<int>(stack.size());
      write_open(c, depth);
      stack.emplace_back(c, 0);
    } else {
      int depth = static_cast<int>(stack.size()) - 1;
      write_close(j, depth);
      stack.pop_back();
    }
  }
  out += "MOTION\nFrames: ";
  out += std::to_string(m.frames);
  out += "\nFrame Time: ";
  put_number(out, m.frame_time);
  out += '\n';
  for (int f = 0; f < m.frames; ++f) {
    const double* row = m.frame(f);
    for (int c = 0; c < nch; ++c) {
      if (c) out += ' ';
      put_number(out, row[c]);
    }
    out += '\n';
  }
  return out;
}

namespace {
// format_bvh with its errors naming `path`.
std::string bvh_text(const std::filesystem::path& path, const Skeleton& skeleton, const Motion& motion) {
  try {
    return format_bvh(skeleton, motion);
  } catch (const InputError& e) {
    std::string what = e.what();
    const std::string prefix = "BVH output: ";
    if (what.compare(0, prefix.size(), prefix) == 0) what.erase(0, prefix.size());
    throw InputError(path.string(), 0, "cannot write BVH: " + what);
  }
}
}  // namespace

void write_bvh(const std::filesystem::path& path, const Skeleton& skeleton, const Motion& motion) {
  write_file_atomic(path, bvh_text(path, skeleton, motion));
}

void write_bvh(OutputSet& outputs, const std::filesystem::path& path, const Skeleton& skeleton, const Motion& motion) {
  outputs.stage(path, bvh_text(path, skeleton, motion));
}

}  // namespace anyrig
