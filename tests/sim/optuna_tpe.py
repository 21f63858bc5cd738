#!/usr/bin/env python3
"""Optuna's TPE sampler as a field_sim strategy (tests/sim/field_sim.cc drives this script).

The surfaces and the noise stay in C++: field_sim starts this script as a child process and plays the role of the
field. Protocol, one line per message, whitespace-separated:
  field_sim -> script:  season <seed> <trials>     start a season (a fresh study, TPESampler(seed=<seed>))
  script -> field_sim:  ask <a> <b> <c>            the next trial's coded settings, each in [-1, 1]
  field_sim -> script:  tell <y>                   its observed success rate in percent
  ... <trials> ask/tell pairs, then the script waits for the next season; EOF ends it.
The sampler is Optuna's default TPESampler (10 random start-up trials, then TPE), seeded per season, maximising.
Needs Debian's python3-optuna (scripts/install-deps.sh, the test set).
"""

import sys

import optuna


def play_season(seed, trials, inp, out):
    sampler = optuna.samplers.TPESampler(seed=seed)
    study = optuna.create_study(direction="maximize", sampler=sampler)
    for _ in range(trials):
        trial = study.ask()
        x = [trial.suggest_float(name, -1.0, 1.0) for name in ("a", "b", "c")]
        out.write("ask %.17g %.17g %.17g\n" % tuple(x))
        out.flush()
        line = inp.readline().split()
        if len(line) != 2 or line[0] != "tell":
            raise SystemExit("optuna_tpe: expected 'tell <y>', got %r" % line)
        study.tell(trial, float(line[1]))


def main():
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    inp, out = sys.stdin, sys.stdout
    for line in inp:
        words = line.split()
        if not words:
            continue
        if words[0] != "season" or len(words) != 3:
            raise SystemExit("optuna_tpe: expected 'season <seed> <trials>', got %r" % words)
        play_season(int(words[1]), int(words[2]), inp, out)


if __name__ == "__main__":
    main()
