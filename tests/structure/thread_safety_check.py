"""clang's thread-safety analysis over the files that hold the store's and the model cache's mutexes, runnable in any
tree (the release build is g++, which ignores the annotations; the clang trees compile everything with
-Werror=thread-safety). Every file must be clean, and a planted violation — a GUARDED_BY member touched without its
mutex, a function called while holding the mutex it EXCLUDES — must be reported, so the check is known to bite.

Usage: thread_safety_check.py --root SOURCE_DIR [--clang clang++-16]
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile

FILES = ["server/store/store_writer.cc", "server/store/sqlite_store.cc", "server/store/fault_vfs.cc",
         "server/live/model_cache.cc"]
PLANTED = '''#include "server/base/mutex.h"
namespace fieldtune {
class Planted {
 public:
  int Unlocked() { return value_; }                  // reads value_ without mu_
  void Inner() EXCLUDES(mu_) { MutexLock lock(&mu_); }
  void Outer() { MutexLock lock(&mu_); Inner(); }     // calls Inner holding mu_
 private:
  Mutex mu_;
  int value_ GUARDED_BY(mu_) = 0;
};
}  // namespace fieldtune
'''
WANT = ["reading variable 'value_' requires holding mutex 'mu_'", "cannot call function 'Inner' while mutex 'mu_' is held"]


def analyse(clang, root, path):
    done = subprocess.run([clang, "-std=c++20", "-fsyntax-only", "-Wthread-safety", "-I", root,
                           "-isystem", "/usr/include/eigen3", path], capture_output=True, text=True)
    return done.returncode, done.stderr


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--root", required=True)
    parser.add_argument("--clang", default="clang++-16")
    args = parser.parse_args()
    clang = shutil.which(args.clang)
    if clang is None:
        print(f"{args.clang} not found: install it (scripts/install-deps.sh test)")
        return 1
    failures = []
    for f in FILES:
        code, err = analyse(clang, args.root, os.path.join(args.root, f))
        if code != 0 or "warning" in err:
            failures.append(f"{f}:\n{err}")
    with tempfile.TemporaryDirectory() as tmp:
        planted = os.path.join(tmp, "planted.cc")
        with open(planted, "w") as out:
            out.write(PLANTED)
        _, err = analyse(clang, args.root, planted)
        missed = [w for w in WANT if w not in err]
        if missed:
            failures.append(f"the planted violations were not reported: {missed}\n{err}")
    for f in failures:
        print(f)
    print(f"thread-safety analysis: {len(FILES)} files clean, 2 planted violations reported" if not failures
          else f"{len(failures)} problems")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
