/* rt_facts.h - the facts the runtime shares with reactc's Python side, generated from
 * reactc/facts.py by `python -m reactc.facts`: do not edit (tests/runtime/test_facts.py
 * fails when the two differ). */
#ifndef REACTC_RT_FACTS_H
#define REACTC_RT_FACTS_H

/* The trace's first columns, before the receptors, virtuals and effector components. */
#define RT_TRACE_FIXED_COLUMNS "t,task,subspace,reaction,step"
#define RT_TRACE_N_FIXED 5

/* The header of a --results file. */
#define RT_RESULTS_HEADER "row,exit,outcome,halt,impact,impact_time,cycles,settle_periods,message"

/* Process exit codes of a controller binary. */
#define RT_EXIT_HALT_OK 0 /* the controller halted ok */
#define RT_EXIT_HALT_ERROR 1 /* the controller halted with an error */
#define RT_EXIT_USAGE 2 /* a usage, binding or environment error: no run */
#define RT_EXIT_FAULT 3 /* a fault with no fault reaction */
#define RT_EXIT_END 4 /* the backend ran out of input or time */
#define RT_EXIT_STOPPED 5 /* SIGTERM or SIGINT: the period in hand finished, outputs dropped */
#define RT_EXIT_OVERRUN 6 /* --realtime --max-overruns N: the Nth overrun halted the run */
#define RT_EXIT_BACKEND_FAULT 7 /* the backend's world became invalid (its physics diverged): the run ends there */

/* The report's "outcome", "halt" and the summary's words for the ends that have them. */
#define RT_OUTCOME_HALT_OK "halted_ok"
#define RT_HALT_WORD_HALT_OK "ok"
#define RT_SAYS_HALT_OK "halt ok"
#define RT_OUTCOME_HALT_ERROR "halted_error"
#define RT_HALT_WORD_HALT_ERROR "error"
#define RT_SAYS_HALT_ERROR "halt error"
#define RT_OUTCOME_FAULT "fault"
#define RT_HALT_WORD_FAULT "fault"
#define RT_SAYS_FAULT "fault"
#define RT_OUTCOME_END "input_end"
#define RT_HALT_WORD_END "none"
#define RT_SAYS_END "ran out of input or time"
#define RT_OUTCOME_OVERRUN "overrun"
#define RT_HALT_WORD_OVERRUN "none"
#define RT_SAYS_OVERRUN "halted by overruns"
#define RT_OUTCOME_BACKEND_FAULT "backend_fault"
#define RT_HALT_WORD_BACKEND_FAULT "none"
#define RT_SAYS_BACKEND_FAULT "backend fault"
#define RT_HALT_WORD_NONE "none"

/* Outcomes a world reports of its own, and its success and failure words by default. */
#define RT_OUTCOME_IMPACT "impact"
#define RT_OUTCOME_TIMEOUT "timeout"
#define RT_OUTCOME_SUCCESS "grasped"
#define RT_OUTCOME_FAILURE "missed"
/* What a success or failure name may not be (an initializer list). */
#define RT_RESERVED_OUTCOMES "halted_ok", "halted_error", "fault", "input_end", "overrun", "backend_fault", "impact", "timeout"
#define RT_N_RESERVED_OUTCOMES 8

/* Kind of a channel value; all values travel as double (bool as 0/1). */
typedef enum rt_kind { RT_BOOL = 0, RT_INT = 1, RT_REAL = 2 } rt_kind_t;
/* The kinds' names, indexed by rt_kind_t (an initializer list). */
#define RT_KIND_NAMES "bool", "int", "real"
/* What the text of a --set value of each kind may be, in words (an initializer list). */
#define RT_KIND_TAKES "true, false, 0 or 1", "an integer", "a finite number"

/* An int value is an integer double within +-RT_INT_VALUE_MAX (exact as int64_t). */
#define RT_INT_VALUE_MAX 9.0e18

/* A requirement's verdict, and its words (an initializer list, by verdict). */
#define RT_VERDICT_SATISFIED 0
#define RT_VERDICT_VIOLATED 1
#define RT_VERDICT_FAULT 2
#define RT_VERDICT_WORDS "satisfied", "violated", "fault"
/* The prefixes of a requirement's columns: its robustness (trace, --results), its verdict. */
#define RT_ROBUSTNESS_PREFIX "rob."
#define RT_VERDICT_PREFIX "req."

#endif
