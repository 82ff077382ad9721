// A driver for the fuzz targets in builds without libFuzzer (gcc, the Release suite): it
// runs the target on every file of the corpus directories, then on a fixed-seed sequence
// of mutants of them, and exits non-zero if the target throws. A crash or abort in the
// target fails the test by itself. The mutations (bit flips, byte insertions and deletions,
// repeated and spliced chunks, tokens the readers look for) are a small deterministic
// subset of what libFuzzer does; with clang, configure -DSHAKETRAJ_FUZZ=ON for the real
// coverage-guided fuzzer (fuzz/CMakeLists.txt).
//
// Usage: fuzz_<name> [-runs=N] [-seed=S] [-max_len=L] DIR...
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

struct Args {
  long runs = 1000;
  unsigned seed = 1;
  std::size_t max_len = 4096;
  std::vector<std::string> dirs;
};

bool flag(const char* arg, const char* name, long& value) {
  const std::size_t n = std::strlen(name);
  if (std::strncmp(arg, name, n) != 0) return false;
  char* end = nullptr;
  value = std::strtol(arg + n, &end, 10);
  if (end == arg + n || *end != '\0' || value < 0) {
    std::fprintf(stderr, "fuzz replay: bad value in '%s' (expected a non-negative integer)\n", arg);
    std::exit(2);
  }
  return true;
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    long v = 0;
    if (flag(argv[i], "-runs=", v)) {
      a.runs = v;
    } else if (flag(argv[i], "-seed=", v)) {
      a.seed = static_cast<unsigned>(v);
    } else if (flag(argv[i], "-max_len=", v)) {
      a.max_len = static_cast<std::size_t>(v);
    } else if (argv[i][0] == '-') {
      std::fprintf(stderr, "fuzz replay: unknown option '%s' (expected -runs=, -seed=, -max_len=)\n", argv[i]);
      std::exit(2);
    } else {
      a.dirs.emplace_back(argv[i]);
    }
  }
  return a;
}

using Bytes = std::vector<std::uint8_t>;

std::vector<Bytes> readCorpus(const std::vector<std::string>& dirs) {
  std::vector<std::filesystem::path> files;
  for (const auto& d : dirs) {
    if (!std::filesystem::is_directory(d)) {
      std::fprintf(stderr, "fuzz replay: corpus directory '%s' does not exist\n", d.c_str());
      std::exit(2);
    }
    for (const auto& e : std::filesystem::directory_iterator(d))
      if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());  // the mutation sequence must not depend on the directory order
  std::vector<Bytes> corpus;
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    corpus.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  return corpus;
}

// Tokens the record and config readers branch on.
const char* const kTokens[] = {
    ",",     "\n",      "\r\n",   " ",   "#",     ":",   "-",   "{",  "}",     "[",         "]",      "e-3",
    "1e308", "-0",      "nan",    "inf", "NPTS=", "DT=", "SEC", "G",  "0.005", "999999999", "table:", "record:",
    "path:", "window:", "scale:", "dt:", "\"",    "'",   "&a",  "*a", "!!",    "<<:"};

Bytes mutate(const std::vector<Bytes>& corpus, std::mt19937& rng, std::size_t max_len) {
  auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng() % std::max<std::size_t>(n, 1)); };
  Bytes b = corpus.empty() ? Bytes{} : corpus[pick(corpus.size())];
  const int count = 1 + static_cast<int>(pick(4));
  for (int m = 0; m < count; ++m) {
    switch (pick(6)) {
      case 0:  // flip a bit
        if (!b.empty()) b[pick(b.size())] ^= static_cast<std::uint8_t>(1u << pick(8));
        break;
      case 1:  // insert a random byte
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(pick(b.size() + 1)), static_cast<std::uint8_t>(rng()));
        break;
      case 2:  // delete a run of bytes
        if (!b.empty()) {
          const std::size_t at = pick(b.size());
          const std::size_t n = 1 + pick(std::min<std::size_t>(16, b.size() - at));
          b.erase(b.begin() + static_cast<std::ptrdiff_t>(at), b.begin() + static_cast<std::ptrdiff_t>(at + n));
        }
        break;
      case 3:  // repeat a chunk
        if (!b.empty()) {
          const std::size_t at = pick(b.size());
          const std::size_t n = 1 + pick(std::min<std::size_t>(64, b.size() - at));
          const Bytes chunk(b.begin() + static_cast<std::ptrdiff_t>(at),
                            b.begin() + static_cast<std::ptrdiff_t>(at + n));
          b.insert(b.begin() + static_cast<std::ptrdiff_t>(pick(b.size() + 1)), chunk.begin(), chunk.end());
        }
        break;
      case 4: {  // splice the tail of another input
        if (corpus.empty()) break;
        const Bytes& o = corpus[pick(corpus.size())];
        const std::size_t cut = pick(b.size() + 1);
        const std::size_t from = pick(o.size() + 1);
        b.resize(cut);
        b.insert(b.end(), o.begin() + static_cast<std::ptrdiff_t>(from), o.end());
        break;
      }
      default: {  // insert a token
        const char* t = kTokens[pick(std::size(kTokens))];
        b.insert(b.begin() + static_cast<std::ptrdiff_t>(pick(b.size() + 1)), t, t + std::strlen(t));
        break;
      }
    }
  }
  if (b.size() > max_len) b.resize(max_len);
  return b;
}

int runOne(const Bytes& b, const char* what) {
  try {
    LLVMFuzzerTestOneInput(b.data(), b.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz replay: %s: uncaught exception: %s\n", what, e.what());
    return 1;
  } catch (...) {
    std::fprintf(stderr, "fuzz replay: %s: uncaught non-standard exception\n", what);
    return 1;
  }
  return 0;
}

void dump(const Bytes& b, const std::string& name) {
  std::ofstream out(name, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

}  // namespace

int main(int argc, char** argv) {
  const Args a = parse(argc, argv);
  const std::vector<Bytes> corpus = readCorpus(a.dirs);
  for (std::size_t i = 0; i < corpus.size(); ++i) {
    if (runOne(corpus[i], "corpus input") != 0) {
      dump(corpus[i], "crash-corpus-" + std::to_string(i));
      return 1;
    }
  }
  std::mt19937 rng(a.seed);
  for (long r = 0; r < a.runs; ++r) {
    const Bytes b = mutate(corpus, rng, a.max_len);
    // Written before the run, so that an abort leaves the input behind.
    const std::string name = "crash-mutant-" + std::to_string(r);
    dump(b, name);
    const int rc = runOne(b, name.c_str());
    if (rc != 0) return rc;
    std::filesystem::remove(name);
  }
  std::printf("fuzz replay: %zu corpus inputs and %ld mutants (seed %u), no failure\n", corpus.size(), a.runs, a.seed);
  return 0;
}
