/* moldseg — a windows-1252 decoder for libxml2 (the declared encoding of
 * real Moldflow exports). */
#include "io/io_private.h"

#include <libxml/encoding.h>


/* The declared encoding of real exports. A table decoder: libxml2 would
 * otherwise go through iconv for every byte. 0x81, 0x8D, 0x8F, 0x90, 0x9D
 * are not assigned: an error, as iconv would report. */
static const unsigned short cp1252_high[32] = {
    0x20AC, 0, 0x201A, 0x0192, 0x201E, 0x2026, 0x2020, 0x2021, 0x02C6, 0x2030, 0x0160,
    0x2039, 0x0152, 0, 0x017D, 0, 0, 0x2018, 0x2019, 0x201C, 0x201D, 0x2022,
    0x2013, 0x2014, 0x02DC, 0x2122, 0x0161, 0x203A, 0x0153, 0, 0x017E, 0x0178};

static int cp1252_to_utf8(unsigned char *out, int *outlen, const unsigned char *in, int *inlen)
{
    int i = 0, o = 0;
    while (i < *inlen) {
        unsigned c = in[i];
        unsigned cp = c < 0x80 ? c : c < 0xA0 ? cp1252_high[c - 0x80] : c;
        if (!cp && c) {
            *outlen = o;
            *inlen = i;
            return -2;
        }
        int need = cp < 0x80 ? 1 : cp < 0x800 ? 2 : 3;
        if (o + need > *outlen)
            break;
        if (need == 1)
            out[o++] = (unsigned char)cp;
        else if (need == 2) {
            out[o++] = (unsigned char)(0xC0 | (cp >> 6));
            out[o++] = (unsigned char)(0x80 | (cp & 0x3F));
        } else {
            out[o++] = (unsigned char)(0xE0 | (cp >> 12));
            out[o++] = (unsigned char)(0x80 | ((cp >> 6) & 0x3F));
            out[o++] = (unsigned char)(0x80 | (cp & 0x3F));
        }
        i++;
    }
    *outlen = o;
    *inlen = i;
    return o;
}

void ms_xml_register_cp1252(void)
{
    static int done;
    if (done)
        return;
    done = 1;
    xmlCharEncodingHandlerPtr h = xmlNewCharEncodingHandler("WINDOWS-1252", cp1252_to_utf8, NULL);
    (void)h; /* registered by libxml2, lives as long as the process */
}

