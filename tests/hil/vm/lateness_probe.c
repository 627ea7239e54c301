/* lateness_probe: how late a periodic real-time thread wakes up.
 *
 *   lateness_probe [--other] [RATE_HZ [DURATION_S [SAMPLES_OUT]]]     (defaults: 2048 Hz, 2 s)
 *
 * Sleeps with clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) to each deadline
 * t0 + k / RATE_HZ and records how late it woke (clock_gettime after the wake-up minus the
 * deadline). Runs SCHED_FIFO with its memory locked when it may (else SCHED_OTHER with a 1 ns
 * timer slack); with --other, as an ordinary process (SCHED_OTHER, the default 50 us timer
 * slack) for comparison. Prints one JSON line: sample count, policy, min / p50 / p99 / max / mean in
 * microseconds and the overruns (wake-ups later than one period). SAMPLES_OUT, if given, gets
 * every lateness in nanoseconds, one a line.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <sched.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <time.h>

static int64_t ts_ns(const struct timespec *t) { return (int64_t)t->tv_sec * 1000000000LL + t->tv_nsec; }

static struct timespec ns_ts(int64_t ns) {
    struct timespec t = {.tv_sec = (time_t)(ns / 1000000000LL), .tv_nsec = (long)(ns % 1000000000LL)};
    return t;
}

static int cmp_i64(const void *a, const void *b) {
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* The q-quantile by the nearest-rank method on sorted data. */
static int64_t quantile(const int64_t *sorted, size_t n, double q) {
    size_t rank = (size_t)(q * (double)n + 0.999999999);
    if (rank < 1) rank = 1;
    if (rank > n) rank = n;
    return sorted[rank - 1];
}

int main(int argc, char **argv) {
    int ordinary = argc > 1 && strcmp(argv[1], "--other") == 0;
    if (ordinary) {
        --argc;
        ++argv;
    }
    long rate = argc > 1 ? strtol(argv[1], NULL, 10) : 2048;
    double duration = argc > 2 ? strtod(argv[2], NULL) : 2.0;
    const char *samples_out = argc > 3 ? argv[3] : NULL;
    if (rate <= 0 || duration <= 0) {
        fprintf(stderr, "usage: lateness_probe [--other] [RATE_HZ [DURATION_S [SAMPLES_OUT]]]\n");
        return 2;
    }
    size_t n = (size_t)((double)rate * duration + 0.5);
    int64_t *late = calloc(n, sizeof *late);
    if (!late) return 2;

    const char *policy = "SCHED_FIFO";
    struct sched_param sp = {.sched_priority = 80};
    if (ordinary) {
        policy = "SCHED_OTHER, default timer slack";
    } else if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0 || sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
        policy = "SCHED_OTHER, 1 ns timer slack";
        prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);
    }

    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    const int64_t t0 = ts_ns(&now) + 10000000LL; /* first deadline 10 ms ahead */
    for (size_t k = 0; k < n; ++k) {
        /* k / rate seconds, exact in integer nanoseconds (2048 Hz: 488281.25 ns a period). */
        int64_t deadline = t0 + (int64_t)((k * 1000000000ULL) / (uint64_t)rate);
        struct timespec d = ns_ts(deadline);
        int rc;
        while ((rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &d, NULL)) == EINTR) {
        }
        if (rc != 0) {
            fprintf(stderr, "clock_nanosleep: %s\n", strerror(rc));
            return 1;
        }
        clock_gettime(CLOCK_MONOTONIC, &now);
        late[k] = ts_ns(&now) - deadline;
    }

    if (samples_out) {
        FILE *f = fopen(samples_out, "w");
        if (!f) {
            perror(samples_out);
            return 1;
        }
        for (size_t k = 0; k < n; ++k) fprintf(f, "%lld\n", (long long)late[k]);
        fclose(f);
    }
    const int64_t period = 1000000000LL / rate;
    size_t overruns = 0;
    double sum = 0;
    for (size_t k = 0; k < n; ++k) {
        sum += (double)late[k];
        if (late[k] > period) ++overruns;
    }
    qsort(late, n, sizeof *late, cmp_i64);
    printf("{\"rate_hz\": %ld, \"samples\": %zu, \"policy\": \"%s\", \"min_us\": %.3f, \"p50_us\": %.3f, "
           "\"p99_us\": %.3f, \"max_us\": %.3f, \"mean_us\": %.3f, \"overruns\": %zu}\n",
           rate, n, policy, (double)late[0] / 1e3, (double)quantile(late, n, 0.50) / 1e3,
           (double)quantile(late, n, 0.99) / 1e3, (double)late[n - 1] / 1e3, sum / (double)n / 1e3, overruns);
    free(late);
    return 0;
}
