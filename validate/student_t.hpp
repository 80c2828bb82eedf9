#pragma once
// Student's t distribution for whole degrees of freedom, for the null's predictive intervals
// (validate/null_spread.hpp): the spread of a few repetitions is itself uncertain.

namespace gd::validate {

// P(|T| ≤ t) for T with `dof` ≥ 1 degrees of freedom.
double student_t_within(double t, int dof);
// The t at which P(|T| ≤ t) reaches `coverage` (the two-sided interval); infinity for dof < 1 or
// coverage ≥ 1.
double student_t_quantile(double coverage, int dof);

}  // namespace gd::validate
