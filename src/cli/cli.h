/* moldseg CLI — subcommands (private to the program). Each returns the exit
 * code: 0 ok, 1 failed run, 2 bad input or usage. */
#ifndef MOLDSEG_CLI_H
#define MOLDSEG_CLI_H

int ms_cli_run(int argc, char **argv);
int ms_cli_burnoff(int argc, char **argv);
int ms_cli_compare(int argc, char **argv);
int ms_cli_convert(int argc, char **argv);
int ms_cli_inspect(int argc, char **argv);
int ms_cli_bench(int argc, char **argv);

/* Print "moldseg: MESSAGE" for a failed status and return its exit code. */
int ms_cli_fail(int status);
/* Print a usage error and return 2. */
int ms_cli_usage(const char *cmd, const char *what);
/* The --rate option of `cmd` (run, compare): a positive number of cm3/s
 * into *rate, 0; else the usage error printed and its exit code. */
int ms_cli_parse_rate(const char *cmd, const char *arg, double *rate);

#endif /* MOLDSEG_CLI_H */
