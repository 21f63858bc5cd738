// The fieldtune executable: dispatches to its subcommands.
#include <cstdio>
#include <cstring>

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0) {
    std::printf("usage: fieldtune <command> [options]\n\ncommands:\n  analyze FILE.csv   offline RSM analysis of a CSV of runs\n");
    return argc < 2 ? 2 : 0;
  }
  std::fprintf(stderr, "fieldtune: unknown command '%s'\n", argv[1]);
  return 2;
}
