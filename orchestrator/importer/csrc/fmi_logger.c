/* The FMI 2.0 logger callback of the fopid importer.
 *
 * fmi2CallbackLogger is variadic (printf-style), which stable Rust cannot define, so this shim
 * formats the message with vsnprintf and hands the finished text to the Rust receiver
 * (`log_message` in orchestrator/src/importer/ffi.rs), installed once per process by
 * `fopid_importer_set_receiver` before any FMU is instantiated. The receiver is passed as a
 * pointer, not linked by name, so that no Rust symbol has to be exported: binaries that link
 * the importer (FMU binaries among them) export only what they mean to. A message longer than
 * the stack buffer is formatted a second time into a heap buffer of the exact size. */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef void (*fopid_receiver)(void *component_environment, const char *instance_name,
                               int status, const char *category, const char *message);

static fopid_receiver receiver = NULL;

void fopid_importer_set_receiver(fopid_receiver r) { receiver = r; }

static void fopid_importer_log_message(void *component_environment, const char *instance_name,
                                       int status, const char *category, const char *message) {
    if (receiver != NULL) {
        receiver(component_environment, instance_name, status, category, message);
    }
}

void fopid_importer_logger(void *component_environment, const char *instance_name, int status,
                           const char *category, const char *message, ...) {
    char stack_buffer[1024];
    va_list args, retry;
    if (message == NULL) {
        fopid_importer_log_message(component_environment, instance_name, status, category, NULL);
        return;
    }
    va_start(args, message);
    va_copy(retry, args);
    int length = vsnprintf(stack_buffer, sizeof stack_buffer, message, args);
    va_end(args);
    if (length < 0) {
        fopid_importer_log_message(component_environment, instance_name, status, category,
                                   "(fopid importer: the FMU passed a message that vsnprintf cannot format)");
    } else if ((size_t)length < sizeof stack_buffer) {
        fopid_importer_log_message(component_environment, instance_name, status, category, stack_buffer);
    } else {
        char *heap_buffer = malloc((size_t)length + 1);
        if (heap_buffer != NULL) {
            vsnprintf(heap_buffer, (size_t)length + 1, message, retry);
            fopid_importer_log_message(component_environment, instance_name, status, category, heap_buffer);
            free(heap_buffer);
        } else {
            /* Out of memory: forward the truncated text rather than nothing. */
            fopid_importer_log_message(component_environment, instance_name, status, category, stack_buffer);
        }
    }
    va_end(retry);
}
