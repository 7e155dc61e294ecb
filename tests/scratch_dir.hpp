#pragma once
// Scratch directories of the tests, under the system temp dir (tilth_<stem>_<pid>...). Each one is
// registered; when the test binary exits they are all removed if every test passed, and kept, their
// paths printed to stderr, if one failed, so what the failing test wrote can still be read.
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <mutex>
#include <set>
#include <string>
#include <system_error>

#include <gtest/gtest.h>

namespace tilth::testing_support {

namespace detail {

class ScratchRegistry {
 public:
  ScratchRegistry() : pid_(::getpid()) {
    // gtest's UnitTest is a function-local static too: built first, it is destroyed after this
    // registry, so Failed() can still be asked below.
    (void)::testing::UnitTest::GetInstance();
  }
  ScratchRegistry(const ScratchRegistry&) = delete;
  ScratchRegistry& operator=(const ScratchRegistry&) = delete;

  ~ScratchRegistry() {
    // Some tests fork children that exit(): a child runs this destructor too, and must never
    // delete the directories its parent is still using.
    if (::getpid() != pid_) return;
    const bool failed = ::testing::UnitTest::GetInstance()->Failed();
    for (const auto& p : paths_) {
      std::error_code ec;
      if (!failed)
        std::filesystem::remove_all(p, ec);  // best effort: a leftover must not fail a passing binary
      else if (std::filesystem::exists(p, ec))
        std::cerr << "kept scratch directory " << p.string() << "\n";
    }
  }

  // Tests run executors with several threads, and a helper may be first called from any of them.
  void add(const std::filesystem::path& p) {
    const std::lock_guard<std::mutex> lock(mutex_);
    paths_.insert(p);
  }

  // A new directory, never one left by an earlier process of the same pid: taken under the lock,
  // so two threads never get the same one.
  std::filesystem::path fresh(const std::string& stem) {
    const std::lock_guard<std::mutex> lock(mutex_);
    const std::filesystem::path base = std::filesystem::temp_directory_path();
    const std::string prefix = "tilth_" + stem + "_" + std::to_string(::getpid()) + "_";
    for (;;) {
      std::filesystem::path p = base / (prefix + std::to_string(counter_++));
      if (std::filesystem::create_directories(p)) {
        paths_.insert(p);
        return p;
      }
    }
  }

 private:
  const pid_t pid_;
  std::mutex mutex_;
  std::set<std::filesystem::path> paths_;
  unsigned long counter_ = 0;
};

inline ScratchRegistry& registry() {
  static ScratchRegistry r;
  return r;
}

}  // namespace detail

// A fresh, empty, unique directory, tilth_<stem>_<pid>_<n>: two calls never return the same one.
inline std::filesystem::path scratch_dir(const std::string& stem) { return detail::registry().fresh(stem); }

// The same path for every call in one process, tilth_<stem>_<pid>, for helpers that reuse it (a
// cache shared by the tests, a store opened twice to resume). Registered, but neither created nor
// emptied: the caller does what it needs.
inline std::filesystem::path scratch_path(const std::string& stem) {
  std::filesystem::path p = std::filesystem::temp_directory_path() / ("tilth_" + stem + "_" + std::to_string(::getpid()));
  detail::registry().add(p);
  return p;
}

}  // namespace tilth::testing_support
