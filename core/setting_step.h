// A factor's resolution (its `step`, e.g. 0.01 rad/s: the finest setting the machine takes): settings rounded to the
// step as the decimal a person would type, without binary float noise. Pure functions; thread-safe.
#pragma once

namespace fieldtune {

// Decimal places of `step` (0.05 -> 2, 0.25 -> 2, 5 -> 0, 0.001 -> 3), or -1 when the step is not a decimal of at
// most 12 places (1/3) or not finite and positive.
int StepDecimals(double step);

// The multiple of `step` nearest `natural` (halves away from zero), as the double nearest that decimal: 3.2358 with
// step 0.01 is 3.24, printed "3.24" (not 3.2400000000000002). A step without a short decimal (StepDecimals -1) gives
// round(natural / step) * step; a step that is not finite and positive gives `natural` unchanged.
double RoundToStep(double natural, double step);

// True when `natural` is a multiple of `step` within a relative 1e-9 of the step (a factor's low and high must be).
bool OnStepGrid(double natural, double step);

}  // namespace fieldtune
