// Clang thread-safety annotations (-Wthread-safety): GUARDED_BY, REQUIRES, EXCLUDES, ACQUIRE, RELEASE, ... as in
// Abseil's thread_annotations.h and the clang documentation. They expand to nothing on other compilers (g++), so
// the release build is unchanged; the clang build (the sanitize preset) checks them. Macros only; thread-safe.
#pragma once

#if defined(__clang__)
#define FIELDTUNE_THREAD_ANNOTATION(x) __attribute__((x))
#else
#define FIELDTUNE_THREAD_ANNOTATION(x)
#endif

#define CAPABILITY(x) FIELDTUNE_THREAD_ANNOTATION(capability(x))
#define SCOPED_CAPABILITY FIELDTUNE_THREAD_ANNOTATION(scoped_lockable)
#define GUARDED_BY(x) FIELDTUNE_THREAD_ANNOTATION(guarded_by(x))
#define PT_GUARDED_BY(x) FIELDTUNE_THREAD_ANNOTATION(pt_guarded_by(x))
#define ACQUIRED_BEFORE(...) FIELDTUNE_THREAD_ANNOTATION(acquired_before(__VA_ARGS__))
#define ACQUIRED_AFTER(...) FIELDTUNE_THREAD_ANNOTATION(acquired_after(__VA_ARGS__))
#define REQUIRES(...) FIELDTUNE_THREAD_ANNOTATION(requires_capability(__VA_ARGS__))
#define ACQUIRE(...) FIELDTUNE_THREAD_ANNOTATION(acquire_capability(__VA_ARGS__))
#define RELEASE(...) FIELDTUNE_THREAD_ANNOTATION(release_capability(__VA_ARGS__))
#define EXCLUDES(...) FIELDTUNE_THREAD_ANNOTATION(locks_excluded(__VA_ARGS__))
#define RETURN_CAPABILITY(x) FIELDTUNE_THREAD_ANNOTATION(lock_returned(x))
#define NO_THREAD_SAFETY_ANALYSIS FIELDTUNE_THREAD_ANNOTATION(no_thread_safety_analysis)
