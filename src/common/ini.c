/* moldseg — the INI dialect of scene and campaign files (ini.h). */
#include "common/ini.h"

#include <stdio.h>
#include <string.h>

/* Trim spaces and tabs at both ends, in place. */
static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    size_t n = strlen(s);
    while (n > 0 && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r'))
        s[--n] = '\0';
    return s;
}

size_t ms_ini_parse(char *text, ms_ini_handler fn, void *user, int *handler_failed)
{
    char section[64] = "";
    size_t line = 0;
    char *p = text;
    *handler_failed = 0;
    if ((unsigned char)p[0] == 0xEF && (unsigned char)p[1] == 0xBB && (unsigned char)p[2] == 0xBF)
        p += 3;
    while (*p) {
        char *nl = strchr(p, '\n'), *next = nl ? nl + 1 : p + strlen(p);
        if (nl)
            *nl = '\0';
        line++;
        char *l = trim(p);
        p = next;
        if (!*l || *l == ';' || *l == '#')
            continue;
        for (char *q = l + 1; *q; q++) /* inline comment */
            if (*q == ';' && (q[-1] == ' ' || q[-1] == '\t')) {
                *q = '\0';
                l = trim(l);
                break;
            }
        if (*l == '[') {
            char *end = strchr(l, ']');
            if (!end || end[1] != '\0' || (size_t)(end - l - 1) >= sizeof section)
                return line;
            *end = '\0';
            snprintf(section, sizeof section, "%s", trim(l + 1));
            if (!fn(user, line, section, NULL, NULL)) {
                *handler_failed = 1;
                return line;
            }
            continue;
        }
        char *eq = strpbrk(l, "=:");
        if (!eq)
            return line;
        *eq = '\0';
        char *name = trim(l), *value = trim(eq + 1);
        if (!*name)
            return line;
        if (!fn(user, line, section, name, value)) {
            *handler_failed = 1;
            return line;
        }
    }
    return 0;
}
