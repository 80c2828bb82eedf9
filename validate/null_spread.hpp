#pragma once
// The null of every metric (trust issue item 2; docs/validate.md, "Tolerances from
// repetitions"): how far two single repetitions of one scenario lie apart on it, and each metric
// judged against that spread rather than against one fit's standard error. The paper averages
// three repetitions per case (Fig. 6a): two repetitions of the same side differ by the bed's own
// randomness, and a verdict must not call that a disagreement.
#include <map>
#include <string>
#include <vector>

#include "validate/alignment.hpp"
#include "validate/comparison_types.hpp"
#include "validate/metric.hpp"
#include "validate/side.hpp"
#include "validate/student_t.hpp"
#include "validate/tolerances.hpp"

namespace gd::validate {

// A metric's value as its null measures it: 1 − IoU for mask_iou, the value otherwise; NaN when
// the metric was not comparable.
double null_value(const Metric& m);

// Every pair of repetitions within each side, compared as two sides of one repetition each with
// the same alignment and tolerances. Empty when neither side has two repetitions.
NullSpread null_from_repetitions(const Side& simulation, const Side& experiment,
                                 const AlignSettings& align, const Tolerances& tol);

// Re-decides each comparable metric against its null: from `repetitions` where it has the
// metric, else from tol.null_rms (the shipped defaults or a --tolerances file's [null]); a metric
// with neither keeps its fixed tolerance. n_sim, n_exp: the sides' repetition counts. The m
// metrics judged so share a 95 % level: each gets Student's t at 1 − 0.05/m, two-sided.
void judge_against_null(std::vector<Metric>& metrics, const NullSpread& repetitions,
                        const Tolerances& tol, int n_sim, int n_exp);

}  // namespace gd::validate
