/* moldseg man — the manual page moldseg.1, made from the same help texts
 * (and so the same key, scheme and capture-rule tables) as --help: the
 * usage, then a section per command of the table (commands.c); the
 * build writes it and `meson install` puts it in man1. */
#include "cli/cli.h"

#include "ms_config.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* One help text into a string (owned by the caller). */
static char *capture(void (*help)(FILE *))
{
    char *buf = NULL;
    size_t n = 0;
    FILE *fp = open_memstream(&buf, &n);
    if (!fp)
        return NULL;
    help(fp);
    fclose(fp);
    return buf;
}

/* Text as roff: backslashes escaped, a line starting with '.' or '\''
 * guarded, hyphens of options kept as minus signs. */
static void roff_text(FILE *out, const char *s)
{
    int bol = 1;
    for (; *s; s++) {
        if (bol && (*s == '.' || *s == '\''))
            fputs("\\&", out);
        if (*s == '\\')
            fputs("\\e", out);
        else if (*s == '-')
            fputs("\\-", out);
        else
            fputc(*s, out);
        bol = *s == '\n';
    }
}

static int section(FILE *out, const char *title, void (*help)(FILE *))
{
    char *text = capture(help);
    if (!text)
        return 1;
    fprintf(out, ".SH %s\n.nf\n", title);
    roff_text(out, text);
    fprintf(out, ".fi\n");
    free(text);
    return 0;
}

int ms_cli_man(FILE *out)
{
    fprintf(out, ".\\\" moldseg.1, written by `moldseg man` from the program's help texts\n");
    fprintf(out, ".TH MOLDSEG 1 \"\" \"moldseg %s\" \"User Commands\"\n", MS_VERSION);
    fprintf(out, ".SH NAME\nmoldseg \\- filler segregation in injection\\-molded parts from "
                 "exported filling results\n");
    fprintf(out, ".SH SYNOPSIS\n.B moldseg\n.I COMMAND\n[options]\n");
    if (section(out, "DESCRIPTION", ms_cli_usage_text))
        return 1;
    for (size_t i = 0; i < ms_cli_n_commands; i++) {
        char title[32];
        size_t k = 0;
        for (const char *c = ms_cli_commands[i].name; *c && k + 1 < sizeof title; c++)
            title[k++] = (char)toupper((unsigned char)*c);
        title[k] = '\0';
        if (section(out, title, ms_cli_commands[i].help))
            return 1;
    }
    fprintf(out, ".SH EXIT STATUS\n.TP\n0\ndone.\n.TP\n1\na run that failed (a bead "
                 "lost, a domain error).\n.TP\n2\nbad input or usage: a file, scene, setting "
                 "or option that is wrong; nothing written.\n.TP\n74\nthe environment: a full "
                 "disk, an I/O error, standard output that cannot be written, no memory "
                 "(sysexits EX_IOERR); nothing half-written left.\n.TP\n130, 143\nstopped "
                 "by SIGINT or SIGTERM.\n");
    fprintf(out, ".SH SEE ALSO\nThe README and docs/ of the moldseg sources: the method, the "
                 "formats, accuracy, validation, reliability.\n");
    return 0;
}

void ms_cli_help_man(FILE *out)
{
    fprintf(out, "usage: moldseg man > moldseg.1\n"
                 "\n"
                 "The manual page moldseg.1 (roff) on standard output, made from the\n"
                 "commands' help texts: read it with `moldseg man | man -l -`. The build\n"
                 "writes it and `meson install` installs it.\n");
}

int ms_cli_man_command(int argc, char **argv)
{
    if (argc == 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
        ms_cli_help_man(stdout);
        return 0;
    }
    if (argc > 1)
        return ms_cli_usage("man", "takes no arguments");
    return ms_cli_man(stdout);
}
