#include "app/process_pool.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <map>
#include <stdexcept>

extern char** environ;

namespace skyprune::app {

namespace {

pid_t spawn(const std::string& exe, const ProcessTask& task) {
  std::vector<std::string> args = {exe};
  args.insert(args.end(), task.args.begin(), task.args.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, task.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("cannot start " + exe + ": " + std::strerror(rc));
  return pid;
}

}  // namespace

void runProcesses(const std::string& exe, const std::vector<ProcessTask>& tasks, int jobs,
                  const std::function<void(std::size_t, int, double)>& on_done) {
  using Clock = std::chrono::steady_clock;
  std::map<pid_t, std::pair<std::size_t, Clock::time_point>> running;
  std::size_t next = 0;
  while (next < tasks.size() || !running.empty()) {
    while (running.size() < static_cast<std::size_t>(std::max(1, jobs)) && next < tasks.size()) {
      const pid_t pid = spawn(exe, tasks[next]);
      running[pid] = {next, Clock::now()};
      ++next;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) break;
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    const double wall_s = std::chrono::duration<double>(Clock::now() - it->second.second).count();
    const std::size_t index = it->second.first;
    running.erase(it);
    on_done(index, code, wall_s);
  }
}

}  // namespace skyprune::app
