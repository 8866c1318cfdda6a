/* moldseg CLI — subcommands (private to the program). Each returns the exit
 * code (ms_status_exit_code): 0 ok, 1 failed run, 2 bad input or usage, 74
 * the environment (disk, I/O, memory). */
#ifndef MOLDSEG_CLI_H
#define MOLDSEG_CLI_H

#include <stdio.h>

/* A whole number 1 .. hi in arg (no sign, nothing after it) into *v; 0
 * when it is not one (util.c). */
int ms_cli_whole_number(const char *arg, unsigned long hi, unsigned *v);

int ms_cli_run(int argc, char **argv);
int ms_cli_burnoff(int argc, char **argv);
int ms_cli_compare(int argc, char **argv);
int ms_cli_convert(int argc, char **argv);
int ms_cli_inspect(int argc, char **argv);
int ms_cli_sweep(int argc, char **argv);
int ms_cli_merge(int argc, char **argv);
int ms_cli_fit(int argc, char **argv);

/* One command of the program. The table of them (commands.c) drives the
 * dispatch (main.c), the usage and the manual page (cmd_man.c). */
struct ms_cli_command {
    const char *name;                  /* argv[1] */
    const char *usage;                 /* its line in the usage, from its name on */
    int (*run)(int argc, char **argv); /* argv[0]: the name */
    void (*help)(FILE *out);           /* COMMAND --help; its section of the man page */
};
extern const struct ms_cli_command ms_cli_commands[];
extern const size_t ms_cli_n_commands;

/* The help texts (COMMAND --help), one per command, and the program's
 * usage (commands.c, from the table); `moldseg man` turns them into the
 * manual page moldseg.1. */
void ms_cli_usage_text(FILE *out);
void ms_cli_help_run(FILE *out);
void ms_cli_help_burnoff(FILE *out);
void ms_cli_help_compare(FILE *out);
void ms_cli_help_convert(FILE *out);
void ms_cli_help_inspect(FILE *out);
void ms_cli_help_sweep(FILE *out);
void ms_cli_help_merge(FILE *out);
void ms_cli_help_fit(FILE *out);
int ms_cli_man(FILE *out);
/* `moldseg man [--help]`: the page on standard output, or its usage. */
int ms_cli_man_command(int argc, char **argv);
void ms_cli_help_man(FILE *out);

/* ---- shared by the commands (util.c) ---- */

/* Print "moldseg: MESSAGE" for a failed status and return its exit code. */
int ms_cli_fail(int status);
/* Print a usage error and return 2. */
int ms_cli_usage(const char *cmd, const char *what);
struct option;
/* getopt_long without getopt's own messages: an unknown option or one
 * without its argument comes back as '?' or ':' for ms_cli_bad_option. */
int ms_cli_getopt(int argc, char **argv, const char *shortopts, const struct option *longopts);
/* The usage error of what ms_cli_getopt returned c for (once: "option
 * --json needs an argument", "unknown option '--foo'"); returns 2. */
int ms_cli_bad_option(const char *cmd, int c, char **argv, const struct option *longopts);
/* The process's exit code: rc, unless standard output could not be
 * written (checked with fflush / ferror), which is said on stderr and
 * gives the environment's code (ms_status_exit_code(MS_ERR_IO)). */
int ms_cli_exit(int rc);
/* The --rate option of `cmd` (run, compare): a positive number of cm3/s
 * into *rate, 0; else the usage error printed and its exit code. */
int ms_cli_parse_rate(const char *cmd, const char *arg, double *rate);

/* An output of a command (--json FILE, ...), checked before any work. */
struct ms_cli_output {
    const char *opt, *path; /* path NULL: not asked for */
    char resolved[4096];    /* the path to write (ms_output_check) */
};
/* One output as ms_output_check (--plot: ms_plot_check_path) against the
 * n inputs; nothing to do when its path is NULL. */
int ms_cli_output_check(struct ms_cli_output *o, const char *const *inputs, size_t n);
/* No two of the n outputs (checked) write the same file ("-" aside). */
int ms_cli_outputs_distinct(const struct ms_cli_output *out, size_t n);

#endif /* MOLDSEG_CLI_H */
