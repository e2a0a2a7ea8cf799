/* The detection every load generator sends, in C so that the Fast DDS
 * generator (bench_processes.cpp) and the Cyclone DDS one (cyclone_load.c)
 * send the same values: a gate's work per frame must not depend on which
 * generator fed it. */
#ifndef CONFGATE_BENCH_LOAD_DETECTION_H
#define CONFGATE_BENCH_LOAD_DETECTION_H

#include <math.h>
#include <stdint.h>

static const double kLoadCy = 0.5;
static const double kLoadArea = 0.05; /* passes the default area threshold */
static const double kLoadAspectRatio = 0.8;
static const double kLoadScore = 0.9;
static const uint32_t kLoadImageSide = 640;

/* Slow drifts, so that the stability proxy sees a changing heading. */
static inline double load_cx(uint64_t sequence) { return 0.5 + 0.05 * sin((double)sequence / 20.0); }
static inline double load_prediction(uint64_t sequence) { return 90.0 + sin((double)sequence / 30.0); }

#endif
