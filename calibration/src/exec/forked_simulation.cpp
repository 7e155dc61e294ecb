#include "forked_simulation.hpp"

#include <poll.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>

#include "caching_executor.hpp"

namespace tilth::calibration {

namespace {
bool write_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

std::string describe_status(int status) {
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return "killed by signal " + std::to_string(sig) + " (" + strsignal(sig) + ")";
  }
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  return "ended with wait status " + std::to_string(status);
}
}  // namespace

ForkedOutcome run_in_forked_child(const SimulationRequest& request, int threads, double timeout_s,
                                  const std::function<void()>& heartbeat, double heartbeat_s) {
  ForkedOutcome out;
  int fds[2];
  if (::pipe(fds) != 0) {
    out.crashed = true;
    out.reason = std::string("pipe() failed: ") + std::strerror(errno);
    return out;
  }
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);  // else the child would repeat buffered output
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    out.crashed = true;
    out.reason = std::string("fork() failed: ") + std::strerror(errno);
    return out;
  }
  if (pid == 0) {
    // Child: run, send the result, leave with _exit so no atexit handler (MPI_Finalize) runs here.
    ::close(fds[0]);
    // If the worker rank dies (SIGKILL, lost node) this child must not live on as an orphan: it
    // would keep computing and keep mpirun's output pipes open, so mpirun would never finish.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(4);  // the parent died before prctl took effect
    // Open MPI's crash handlers (backtrace printing) are inherited; a crash here is expected and
    // reported by the parent, so die quietly and leave no core file behind.
    for (int sig : {SIGSEGV, SIGABRT, SIGBUS, SIGFPE, SIGILL}) std::signal(sig, SIG_DFL);
    rlimit no_core{0, 0};
    ::setrlimit(RLIMIT_CORE, &no_core);
    const SimulationResult r = run_one_safely(request, threads);
    const bool sent = write_all(fds[1], r.to_json().dump());
    ::close(fds[1]);
    ::_exit(sent ? 0 : 3);
  }
  ::close(fds[1]);

  std::string text;
  bool timed_out = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  char buf[65536];
  const int beat_ms = static_cast<int>(std::max(1.0, heartbeat_s * 1000.0));
  auto next_beat = std::chrono::steady_clock::now() + std::chrono::milliseconds(beat_ms);
  for (;;) {
    int wait_ms = heartbeat ? beat_ms : -1;
    if (timeout_s > 0) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) {
        timed_out = true;
        break;
      }
      const int left_ms = static_cast<int>(std::min<long long>(left.count(), 1000 * 60 * 60));
      wait_ms = wait_ms < 0 ? left_ms : std::min(wait_ms, left_ms);
    }
    if (heartbeat && std::chrono::steady_clock::now() >= next_beat) {
      heartbeat();
      next_beat = std::chrono::steady_clock::now() + std::chrono::milliseconds(beat_ms);
    }
    pollfd p{fds[0], POLLIN, 0};
    const int rc = ::poll(&p, 1, wait_ms);
    if (rc < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (rc == 0) continue;  // re-check the deadline
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (n == 0) break;  // child closed its end: finished or died
    text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    out.crashed = true;
    out.reason = "timed out after " + std::to_string(timeout_s) + " s and was killed";
    return out;
  }
  if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
    out.crashed = true;
    out.reason = "simulation process " + describe_status(status);
    return out;
  }
  try {
    out.result = SimulationResult::from_json(nlohmann::json::parse(text));
  } catch (const std::exception& e) {
    out.crashed = true;
    out.reason = std::string("simulation process sent an unreadable result: ") + e.what();
  }
  return out;
}

}  // namespace tilth::calibration
