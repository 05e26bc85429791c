// A leak to check that test_memory.py sees one (its docstring has the command): preloaded into
// the server, it keeps LEAK_BYTES (default 100) bytes, written to, on every sendmsg and send,
// which is about one per response. Not built by the project.
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/types.h>

void* volatile leak_shim_last;  // keeps the compiler from dropping the allocation

static void leak(void) {
  const char* s = getenv("LEAK_BYTES");
  const size_t n = s ? (size_t)strtoul(s, NULL, 10) : 100;
  if (n == 0) return;
  char* p = malloc(n);
  if (p) memset(p, 1, n);
  leak_shim_last = p;
}

ssize_t sendmsg(int fd, const struct msghdr* msg, int flags) {
  static ssize_t (*real)(int, const struct msghdr*, int);
  if (!real) real = (ssize_t (*)(int, const struct msghdr*, int))dlsym(RTLD_NEXT, "sendmsg");
  leak();
  return real(fd, msg, flags);
}

ssize_t send(int fd, const void* buf, size_t len, int flags) {
  static ssize_t (*real)(int, const void*, size_t, int);
  if (!real) real = (ssize_t (*)(int, const void*, size_t, int))dlsym(RTLD_NEXT, "send");
  leak();
  return real(fd, buf, len, flags);
}
