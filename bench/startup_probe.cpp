// The start-up probe of bench/startup.sh: loads each shared library named on the command line
// with dlopen, in order (lazy binding, as for a program's own dependencies; Debian's libraries
// are linked -z now and bind at once anyway), which runs their static initializers, and exits.
// Timing it with no arguments and with one library gives what that library and its dependency
// tree add to the start of any program that links it.
#include <dlfcn.h>

#include <cstdio>

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (!dlopen(argv[i], RTLD_LAZY | RTLD_GLOBAL)) {
      std::fprintf(stderr, "startup_probe: %s\n", dlerror());
      return 1;
    }
  return 0;
}
