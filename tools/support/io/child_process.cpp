// SPDX-License-Identifier: MIT
// OpenMesh and Assimp in a child process: a crash, a hang or an allocation storm inside a
// third-party reader ends the child, never the tool, and becomes an error naming the file.
#include "child_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <new>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "loaders.h"

// RLIMIT_AS cannot bound a sanitized process: AddressSanitizer reserves terabytes of shadow
// address space at start-up, so any limit below that fails every later mapping. There the
// parent watches the child's resident memory instead.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define VERTEXPIPE_SANITIZED_BUILD 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define VERTEXPIPE_SANITIZED_BUILD 1
#endif
#endif

namespace vertexpipe::io::detail {
namespace {

constexpr uint32_t kMagic = 0x5750'5056;     // the bytes "VPPW"
constexpr uint32_t kEndMagic = 0x3144'4e45;  // the bytes "END1"
constexpr uint32_t kVersion = 2;
constexpr uint32_t kMaxString = 65536;

ChildFault g_fault = ChildFault::kNone;

// ---- The answer, written by the child.

class Writer {
 public:
  template <class T>
  void put(const T& value) {
    const auto* p = reinterpret_cast<const char*>(&value);
    bytes_.append(p, sizeof(T));
  }
  template <class T>
  void array(const std::vector<T>& values) {
    bytes_.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
  }
  void string(const std::string& s) {
    const std::string kept = s.substr(0, kMaxString);
    put(static_cast<uint32_t>(kept.size()));
    bytes_ += kept;
  }
  void matrix(const glm::mat4& m) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) put(m[c][r]);
  }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

// ---- The answer, read by the parent: nothing is allocated before the bytes are there.

struct Malformed {
  std::string what;
};

class Reader {
 public:
  Reader(const char* data, size_t size) : data_(data), size_(size) {}
  template <class T>
  T get(const char* what) {
    T value;
    need(sizeof(T), what);
    std::memcpy(&value, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  template <class T>
  void array(std::vector<T>* out, uint64_t count, const char* what) {
    if (count > (size_ - pos_) / sizeof(T)) throw Malformed{std::string(what) + " past the end"};
    out->resize(static_cast<size_t>(count));
    // memcpy from or to the null data() of an empty vector is undefined even for 0 bytes
    // (fuzz_answer found a 0-corner answer).
    if (count > 0) std::memcpy(out->data(), data_ + pos_, static_cast<size_t>(count) * sizeof(T));
    pos_ += static_cast<size_t>(count) * sizeof(T);
  }
  std::string string(const char* what) {
    const auto length = get<uint32_t>(what);
    if (length > kMaxString) throw Malformed{std::string(what) + " longer than 65536 bytes"};
    need(length, what);
    std::string s(data_ + pos_, length);
    pos_ += length;
    return s;
  }
  glm::mat4 matrix(const char* what) {
    glm::mat4 m;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m[c][r] = get<float>(what);
    return m;
  }
  size_t remaining() const { return size_ - pos_; }

 private:
  void need(size_t bytes, const char* what) const {
    if (bytes > size_ - pos_) throw Malformed{std::string(what) + " past the end"};
  }
  const char* data_;
  size_t size_;
  size_t pos_ = 0;
};

void encodeLoaded(const LoadedMesh& loaded, Writer* w) {
  const meshdata::MeshData& m = loaded.mesh;
  w->string(loaded.loader);
  w->put(static_cast<uint8_t>(loaded.normals_from_file));
  w->put(static_cast<uint8_t>(loaded.texcoords_from_file));
  w->put(static_cast<uint64_t>(loaded.computed_normals));
  w->put(static_cast<uint64_t>(loaded.missing_texcoords));
  w->put(static_cast<uint64_t>(m.vertexCount()));
  for (const auto& a : m.position) w->array(a);
  for (const auto& a : m.normal) w->array(a);
  for (const auto& a : m.texcoord) w->array(a);
  w->put(static_cast<uint64_t>(m.triangles.size()));
  w->array(m.triangles);
  w->put(m.influences);
  w->put(m.bone_count);
  for (uint32_t j = 0; j < m.influences; ++j) {
    w->array(m.index_u16[j]);
    w->array(m.weight[j]);
  }
  for (const glm::mat4& p : m.palette) w->matrix(p);
  const Skinning& s = loaded.skinning;
  for (size_t b = 0; b < m.palette.size(); ++b) {
    w->string(b < s.bone_names.size() ? s.bone_names[b] : std::string());
    w->matrix(b < s.offsets.size() ? s.offsets[b] : glm::mat4(1.0f));
    w->matrix(b < s.bind_pose.size() ? s.bind_pose[b] : glm::mat4(1.0f));
  }
  w->string(s.animation_name);
  w->put(s.animation_seconds);
  w->put(static_cast<uint64_t>(s.animation_count));
  for (size_t k = 0; k < 9; ++k)
    w->put(static_cast<uint64_t>(k < s.influence_histogram.size() ? s.influence_histogram[k] : 0));
  w->put(static_cast<uint64_t>(s.vertices_over_limit));
  w->put(s.largest_dropped_weight);
  w->put(static_cast<uint64_t>(s.rigid_meshes));
}

void decodeLoaded(Reader* r, const LoadOptions& options, LoadedMesh* out) {
  LoadedMesh loaded;
  meshdata::MeshData& m = loaded.mesh;
  loaded.loader = r->string("the loader name");
  loaded.normals_from_file = r->get<uint8_t>("a flag") != 0;
  loaded.texcoords_from_file = r->get<uint8_t>("a flag") != 0;
  const auto computed = r->get<uint64_t>("a count");
  const auto missing = r->get<uint64_t>("a count");
  const auto n = r->get<uint64_t>("the vertex count");
  if (n == 0 || n > options.max_vertices)
    throw Malformed{std::to_string(n) + " vertices (1 to " + std::to_string(options.max_vertices) +
                    ")"};
  if (computed > n || missing > n)
    throw Malformed{"more computed or missing vertices than vertices"};
  loaded.computed_normals = static_cast<size_t>(computed);
  loaded.missing_texcoords = static_cast<size_t>(missing);
  for (auto& a : m.position) r->array(&a, n, "positions");
  for (auto& a : m.normal) r->array(&a, n, "normals");
  for (auto& a : m.texcoord) r->array(&a, n, "texture coordinates");
  r->array(&m.triangles, r->get<uint64_t>("the corner count"), "triangles");
  m.influences = r->get<uint32_t>("the influence count");
  m.bone_count = r->get<uint32_t>("the bone count");
  if (m.influences > kMaxInfluences || m.bone_count > 65536 ||
      (m.influences == 0) != (m.bone_count == 0))
    throw Malformed{std::to_string(m.influences) + " influences, " + std::to_string(m.bone_count) +
                    " bones"};
  for (uint32_t j = 0; j < m.influences; ++j) {
    r->array(&m.index_u16[j], n, "bone indices");
    r->array(&m.weight[j], n, "weights");
  }
  if (m.bone_count > r->remaining() / 64) throw Malformed{"the palette past the end"};
  for (uint32_t b = 0; b < m.bone_count; ++b) m.palette.push_back(r->matrix("the palette"));
  Skinning& s = loaded.skinning;
  for (uint32_t b = 0; b < m.bone_count; ++b) {
    s.bone_names.push_back(r->string("a bone name"));
    s.offsets.push_back(r->matrix("an offset matrix"));
    s.bind_pose.push_back(r->matrix("a bind pose"));
  }
  s.animation_name = r->string("the animation name");
  s.animation_seconds = r->get<double>("the animation length");
  s.animation_count = static_cast<size_t>(r->get<uint64_t>("the animation count"));
  for (size_t k = 0; k < 9; ++k)
    s.influence_histogram[k] = static_cast<size_t>(r->get<uint64_t>("the histogram"));
  s.vertices_over_limit = static_cast<size_t>(r->get<uint64_t>("a count"));
  s.largest_dropped_weight = r->get<float>("a weight");
  s.rigid_meshes = static_cast<size_t>(r->get<uint64_t>("a count"));
  if (m.bone_count > 0 && m.bone_count <= 256)
    for (uint32_t j = 0; j < m.influences; ++j)
      m.index_u8[j].assign(m.index_u16[j].begin(), m.index_u16[j].end());
  *out = std::move(loaded);
}

// ---- The child.

bool writeAll(int fd, const char* data, size_t size) {
  while (size > 0) {
    const ssize_t written = write(fd, data, size);
    if (written < 0 && errno == EINTR) continue;
    if (written <= 0) return false;
    data += written;
    size -= static_cast<size_t>(written);
  }
  return true;
}

#ifdef VERTEXPIPE_SANITIZED_BUILD
size_t residentBytes(pid_t pid) {
  std::ifstream statm("/proc/" + std::to_string(pid) + "/statm");
  size_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * static_cast<size_t>(sysconf(_SC_PAGESIZE));
}
#else
size_t addressSpaceInUse() {
  std::ifstream statm("/proc/self/statm");
  size_t pages = 0;
  statm >> pages;
  return pages * static_cast<size_t>(sysconf(_SC_PAGESIZE));
}
#endif

void limitChild(const LoadOptions& options) {
  // The default action of the fatal signals: a crash ends the child with its signal, which the
  // parent reports, instead of a sanitizer's or libFuzzer's handler reporting it as a bug.
  for (const int s : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGXCPU, SIGPIPE})
    signal(s, SIG_DFL);
  prctl(PR_SET_PDEATHSIG, SIGKILL);  // a parent that dies takes the child along
  const rlimit no_core{0, 0};
  setrlimit(RLIMIT_CORE, &no_core);
  // RLIMIT_CPU counts whole seconds, so a profiling timer on the process's CPU time ends the
  // child at the exact limit (SIGPROF's default action), and the rlimit stays the backstop.
  signal(SIGPROF, SIG_DFL);
  const double cpu_seconds = std::max(options.loader_cpu_seconds, 1e-3);
  itimerval cpu_timer{};
  cpu_timer.it_value.tv_sec = static_cast<time_t>(cpu_seconds);
  cpu_timer.it_value.tv_usec = static_cast<suseconds_t>(
      (cpu_seconds - static_cast<double>(cpu_timer.it_value.tv_sec)) * 1e6);
  setitimer(ITIMER_PROF, &cpu_timer, nullptr);
  const auto cpu = static_cast<rlim_t>(std::ceil(std::max(cpu_seconds, 1.0)));
  const rlimit cpu_limit{cpu, cpu + 1};  // SIGXCPU at the soft limit, SIGKILL one second later
  setrlimit(RLIMIT_CPU, &cpu_limit);
#ifndef VERTEXPIPE_SANITIZED_BUILD
  // What the process already maps (the parent's heap, libraries) plus the budget.
  const rlim_t space = static_cast<rlim_t>(addressSpaceInUse() + options.loader_memory_bytes);
  const rlimit memory_limit{space, space};
  setrlimit(RLIMIT_AS, &memory_limit);
#endif
  if (std::getenv("VERTEXPIPE_LOADER_STDERR") == nullptr) {
    const int null = open("/dev/null", O_RDWR);
    if (null >= 0) {
      dup2(null, STDIN_FILENO);
      dup2(null, STDOUT_FILENO);
      dup2(null, STDERR_FILENO);
      if (null > STDERR_FILENO) close(null);
    }
  }
}

// The test faults that act before the load; the answer's are applied in childMain.
void misbehaveEarly(ChildFault fault, int fd) {
  switch (fault) {
    case ChildFault::kCrash:
      raise(SIGSEGV);
      break;
    case ChildFault::kAbort:
      std::abort();
    case ChildFault::kHang:
      for (;;) pause();
    case ChildFault::kSpin: {
      volatile uint64_t x = 0;
      for (;;) x = x + 1;
    }
    case ChildFault::kAllocate: {
      std::vector<std::vector<char>> blocks;
      for (;;) blocks.emplace_back(size_t{16} << 20, '\1');
    }
    case ChildFault::kExitNonZero:
      _exit(3);
    case ChildFault::kSilent:
      _exit(0);
    case ChildFault::kFlood: {
      const std::vector<char> block(1 << 16, 'x');
      while (writeAll(fd, block.data(), block.size())) {
      }
      _exit(0);
    }
    default:
      break;
  }
}

[[noreturn]] void childMain(int fd, const char* data, size_t size, const std::string& path,
                            const std::string& name, const std::string& extension,
                            const LoadOptions& options) {
  limitChild(options);
  std::string answer;
  try {
    LoadedMesh loaded;
    Result result;
    try {
      misbehaveEarly(g_fault, fd);
      result = isStaticFormat(extension)
                   ? loadWithOpenMesh(data, size, name, extension, options, &loaded)
                   : loadWithAssimp(data, size, path, name, extension, options, &loaded);
    } catch (const std::bad_alloc&) {
      result =
          Result::failure(name + ": " + (isStaticFormat(extension) ? "openmesh" : "assimp") +
                          " (in its child process) ran out of its " +
                          std::to_string(options.loader_memory_bytes >> 20) + " MB memory limit");
    }
    if (g_fault == ChildFault::kIndexPastMesh && result && !loaded.mesh.triangles.empty())
      loaded.mesh.triangles[0] = static_cast<uint32_t>(loaded.mesh.vertexCount());
    answer = encodeAnswer(result, loaded);
  } catch (...) {
    answer = encodeAnswer(Result::failure(name + ": the loader failed"), LoadedMesh{});
  }
  if (g_fault == ChildFault::kGarbage) {
    uint64_t state = 0x9e3779b97f4a7c15u;
    for (char& c : answer) {
      state = state * 6364136223846793005u + 1442695040888963407u;
      c = static_cast<char>(state >> 56);
    }
  } else if (g_fault == ChildFault::kTruncate) {
    answer.resize(answer.size() / 2);
  } else if (g_fault == ChildFault::kHugeCount) {
    // The vertex count sits after the header, the outcome, the loader name, two flags and two
    // counts.
    const size_t at =
        16 + 1 + 4 + std::strlen(isStaticFormat(extension) ? "openmesh" : "assimp") + 2 + 16;
    const uint64_t huge = uint64_t{1} << 40;
    if (answer.size() >= at + 8) std::memcpy(&answer[at], &huge, 8);
  }
  writeAll(fd, answer.data(), answer.size());
  _exit(0);
}

std::string number(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

std::string signalName(int s) {
  const char* text = strsignal(s);
  return "signal " + std::to_string(s) + (text != nullptr ? std::string(" (") + text + ")" : "");
}

}  // namespace

void setChildFaultForTesting(ChildFault fault) { g_fault = fault; }

std::string encodeAnswer(const Result& result, const LoadedMesh& loaded) {
  Writer body;
  body.put(static_cast<uint8_t>(result ? 0 : 1));
  if (result)
    encodeLoaded(loaded, &body);
  else
    body.string(result.error);
  Writer all;
  all.put(kMagic);
  all.put(kVersion);
  all.put(static_cast<uint64_t>(body.bytes().size()));
  all.bytes() += body.bytes();
  all.put(kEndMagic);
  return std::move(all.bytes());
}

Result decodeAnswer(const char* data, size_t size, const std::string& name,
                    const std::string& library, const LoadOptions& options, LoadedMesh* out) {
  const auto malformed = [&](const std::string& what) {
    return Result::failure(name + ": " + library +
                           " (in its child process) sent a malformed answer: " + what);
  };
  try {
    Reader header(data, size);
    if (header.get<uint32_t>("the header") != kMagic) return malformed("not the pipe format");
    const auto version = header.get<uint32_t>("the header");
    if (version != kVersion)
      return malformed("version " + std::to_string(version) + ", expected " +
                       std::to_string(kVersion));
    const auto length = header.get<uint64_t>("the header");
    if (header.remaining() < 4 || length != header.remaining() - 4)
      return malformed("a body of " + std::to_string(length) + " bytes in " + std::to_string(size) +
                       " bytes");
    Reader body(data + 16, static_cast<size_t>(length));
    uint32_t end;
    std::memcpy(&end, data + 16 + length, 4);
    if (end != kEndMagic) return malformed("no end marker");
    const auto outcome = body.get<uint8_t>("the outcome");
    if (outcome > 1) return malformed("outcome " + std::to_string(outcome));
    if (outcome == 1) {
      std::string message = body.string("the message");
      if (body.remaining() != 0) return malformed("bytes after the message");
      for (char& c : message)
        if (static_cast<unsigned char>(c) < 0x20) c = ' ';
      if (message.rfind(name + ": ", 0) != 0) message = name + ": " + message;
      return Result::failure(message);
    }
    LoadedMesh loaded;
    decodeLoaded(&body, options, &loaded);
    if (body.remaining() != 0)
      return malformed(std::to_string(body.remaining()) + " bytes after the mesh");
    if (std::string problem = loadedMeshProblem(loaded, options); !problem.empty())
      return Result::failure(name + ": " + library + " (in its child process) gave a mesh with " +
                             problem);
    loaded.mesh.name = name;
    *out = std::move(loaded);
    return Result::success();
  } catch (const Malformed& e) {
    return malformed(e.what);
  } catch (const std::bad_alloc&) {
    return malformed("too large to hold");
  }
}

Result loadInChildProcess(const char* data, size_t size, const std::string& path,
                          const std::string& name, const std::string& extension,
                          const LoadOptions& options, LoadedMesh* out) {
  const std::string library = isStaticFormat(extension) ? "openmesh" : "assimp";
  const auto failure = [&](const std::string& what) {
    return Result::failure(name + ": " + library + " (in its child process) " + what);
  };
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return failure("could not start: no pipe");
  // fork() without exec(): the child is a copy of this process, which is single-threaded while
  // it loads (the tool, the tests and the fuzz targets are). A thread of the parent holding a
  // lock at the fork would leave that lock held in the child forever: the wall-clock limit below
  // then ends it like any other hang.
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return failure("could not start: fork failed");
  }
  if (pid == 0) {
    close(fds[0]);
    childMain(fds[1], data, size, path, name, extension, options);
  }
  close(fds[1]);

  // Read the answer until the child closes its end, within the wall-clock limit and the size the
  // child could have built within its memory limit.
  using Clock = std::chrono::steady_clock;
  const auto deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(
                         std::chrono::duration<double>(options.loader_wall_seconds));
  std::string answer;
  std::string stopped;  // why the parent killed the child, if it did
  char buffer[1 << 16];
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) {
      stopped = "took longer than " + number(options.loader_wall_seconds) + " s";
      break;
    }
#ifdef VERTEXPIPE_SANITIZED_BUILD
    if (residentBytes(pid) > options.loader_memory_bytes) {
      stopped = "used more than its " + std::to_string(options.loader_memory_bytes >> 20) +
                " MB memory limit";
      break;
    }
    const int wait_ms = static_cast<int>(std::min<int64_t>(left.count(), 20));
#else
    const int wait_ms = static_cast<int>(std::min<int64_t>(left.count(), 1000));
#endif
    pollfd p{fds[0], POLLIN, 0};
    const int ready = poll(&p, 1, wait_ms);
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    const ssize_t got = read(fds[0], buffer, sizeof(buffer));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) break;  // the child closed the pipe
    if (answer.size() + static_cast<size_t>(got) > options.loader_memory_bytes) {
      stopped = "sent more than its " + std::to_string(options.loader_memory_bytes >> 20) +
                " MB memory limit";
      break;
    }
    answer.append(buffer, static_cast<size_t>(got));
  }
  close(fds[0]);
  // The child has closed the pipe, or is being stopped; a child that closed it and lives on is
  // stopped at the deadline.
  int status = 0;
  for (;;) {
    if (!stopped.empty()) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return failure(stopped + "; stopped");
    }
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) return failure("vanished");
    if (Clock::now() >= deadline)
      stopped = "took longer than " + number(options.loader_wall_seconds) + " s";
    else
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (WIFSIGNALED(status)) {
    const int s = WTERMSIG(status);
    if (s == SIGXCPU || s == SIGPROF)
      return failure("was killed by " + signalName(s) + ": more than " +
                     number(options.loader_cpu_seconds) + " s of CPU time");
    return failure("was killed by " + signalName(s));
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) != 0)
    return failure("exited with status " + std::to_string(WEXITSTATUS(status)) +
                   " without an answer");
  if (answer.empty()) return failure("exited without an answer");
  return decodeAnswer(answer.data(), answer.size(), name, library, options, out);
}

}  // namespace vertexpipe::io::detail
