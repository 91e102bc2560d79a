/* The signal table: a table player, the source of a signal for a co-simulation that carries its
 * inputs as FMUs (the SSP export of a scenario, docs/ssp.md). Its one output is the table's value
 * at the current time: linear between rows (the end values held outside the table) or held, each
 * row's value from its time until the next row's.
 *
 * The table is the resource file resources/table.csv (fmu_models/signal_table/table.py writes
 * it): a header line "t,value", then one row per line, two decimal numbers, t in s (the simulation's
 * time), strictly increasing. Numbers are read with the C library's strtod whatever
 * the host's locale (its decimal point is substituted for '.').
 *
 * This header names the model's state arrays and includes the interface every model implements
 * (model_interface.h, the FMI layer's). */
#ifndef MODEL_H
#define MODEL_H

/* The state arrays: none (the output is the table at the output time), one of length 0. */
enum { MODEL_STATE_NONE, MODEL_STATE_ARRAYS };

#include "model_interface.h"

#endif
