/*
 * The importer's fmi2CallbackLogger. The FMU calls it with a printf format and variadic
 * arguments; defining a C variadic function in Rust is not stable, so this shim formats the
 * message with vsnprintf and hands the text to a Rust callback.
 *
 * componentEnvironment points to the instance's log sink (harness::fmu::logger::LogSink), a
 * #[repr(C)] struct whose first field is the Rust callback. This file references no Rust
 * symbol, so link order does not matter.
 */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*harness_log_fn)(void *sink, const char *instance, int status,
                               const char *category, const char *message);

void harness_fmu_logger(void *env, const char *instance, int status, const char *category,
                        const char *format, ...) {
    char stack[1024];
    char *heap = NULL;
    const char *text = stack;
    va_list args;
    int n;

    if (env == NULL) {
        /* No sink: an FMU that lost its componentEnvironment. Say so rather than drop it. */
        fprintf(stderr, "[%s] (FMU logged without componentEnvironment): %s\n",
                instance ? instance : "?", format ? format : "");
        return;
    }
    harness_log_fn callback = *(harness_log_fn *)env;
    if (format == NULL) {
        callback(env, instance, status, category, "(NULL message)");
        return;
    }

    va_start(args, format);
    n = vsnprintf(stack, sizeof stack, format, args);
    va_end(args);

    if (n < 0) {
        /* An encoding error: pass the unformatted text. */
        text = format;
    } else if ((size_t)n >= sizeof stack) {
        heap = malloc((size_t)n + 1);
        if (heap != NULL) {
            va_start(args, format);
            vsnprintf(heap, (size_t)n + 1, format, args);
            va_end(args);
            text = heap;
        } /* else: keep the truncated text in stack */
    }
    callback(env, instance, status, category, text);
    free(heap);
}
