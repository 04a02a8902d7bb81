/* An LD_PRELOAD shim that makes chosen system calls fail, for the fault tests
 * (tests/e2e/test_faults.cpp): a call on a descriptor whose path contains the text in its variable
 * fails with that errno, after the first GYROCAL_FAULT_SKIP such calls have passed.
 *   GYROCAL_FAULT_FSYNC=text   fsync fails with EIO
 *   GYROCAL_FAULT_WRITE=text   write fails with ENOSPC
 *   GYROCAL_FAULT_READ=text    read fails with EIO
 * Every other call goes to the C library unchanged. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* The C library's own `name` (dlsym's object pointer copied into a function pointer, as
 * POSIX allows). */
static void next_symbol(const char* name, void* function_pointer) {
  void* symbol = dlsym(RTLD_NEXT, name);
  memcpy(function_pointer, &symbol, sizeof symbol);
}

static int path_matches(int fd, const char* variable) {
  const char* wanted = getenv(variable);
  if (!wanted || !*wanted) return 0;
  char link[64], path[4096];
  snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  const ssize_t n = readlink(link, path, sizeof path - 1);
  if (n <= 0) return 0;
  path[n] = '\0';
  return strstr(path, wanted) != NULL;
}

/* Whether this matching call is to fail: every one after the first GYROCAL_FAULT_SKIP. */
static int fails(int fd, const char* variable) {
  static int seen = 0;
  if (!path_matches(fd, variable)) return 0;
  const char* skip = getenv("GYROCAL_FAULT_SKIP");
  return seen++ >= (skip ? atoi(skip) : 0);
}

int fsync(int fd) {
  static int (*real)(int) = NULL;
  if (!real) next_symbol("fsync", &real);
  if (fails(fd, "GYROCAL_FAULT_FSYNC")) {
    errno = EIO;
    return -1;
  }
  return real(fd);
}

ssize_t write(int fd, const void* data, size_t size) {
  static ssize_t (*real)(int, const void*, size_t) = NULL;
  if (!real) next_symbol("write", &real);
  if (fd > 2 && fails(fd, "GYROCAL_FAULT_WRITE")) {
    errno = ENOSPC;
    return -1;
  }
  return real(fd, data, size);
}

ssize_t read(int fd, void* data, size_t size) {
  static ssize_t (*real)(int, void*, size_t) = NULL;
  if (!real) next_symbol("read", &real);
  if (fd > 2 && fails(fd, "GYROCAL_FAULT_READ")) {
    errno = EIO;
    return -1;
  }
  return real(fd, data, size);
}
