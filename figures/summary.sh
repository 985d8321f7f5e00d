#!/bin/sh
# summary.sh CSV...: key numbers of each curve of the panel CSVs, for the
# gallery's comparison with the paper (README.md). Per series and mode:
#   k+    secant slope d(s/E)/dF^d from the origin to the first point > 0
#   k-    the same to the first point < 0 (normal modes: compression)
#   s1e-3 s/E at F^d - 1 = 1e-3 (in units of mu p / E = 3.03e-5: "mu p")
#   kl+   slope between F^d - 1 = 2e-3 and 1e-2 (kl-: between -2e-3 and -1e-2)
#   smax  the largest s/E reached for F^d > 0 (in mu p) and where
#   s_end s/E at the last point > 0 (in mu p); Fd_end; end code (0 complete,
#         1 no convergence beyond, 2 time budget)
set -u
awk -F, '
    /^#/ || /^series,/ { next }
    {
        key = FILENAME ":" $1 ":" $2
        if (!(key in seen)) { seen[key] = 1; order[++n] = key }
        fd = $3 + 0; s = $4 + 0
        if (fd > 0 && (!(key in fpos) || fd < fpos[key])) { fpos[key] = fd; spos[key] = s }
        if (fd < 0 && (!(key in fneg) || fd > fneg[key])) { fneg[key] = fd; sneg[key] = s }
        if (fd > 0 && (!(key in smax) || s > smax[key])) { smax[key] = s; fmax[key] = fd }
        if (fd > 0.00099999 && fd < 0.00100001) s3[key] = s
        if (fd > 0.0019999 && fd < 0.0020001) a2[key] = s
        if (fd > 0.0099999 && fd < 0.0100001) a10[key] = s
        if (fd < -0.0019999 && fd > -0.0020001) b2[key] = s
        if (fd < -0.0099999 && fd > -0.0100001) b10[key] = s
        if (fd > 0 && (!(key in fend) || fd >= fend[key])) { fend[key] = fd; send[key] = s; code[key] = $5 }
    }
    END {
        mup = 0.6 * 5.05e-5
        printf "%-10s %-6s %-3s %8s %8s %8s %8s %8s %17s %8s %8s %3s\n", "file", "series", "mode", "k+", "k-", "kl+", "kl-", "s1e-3", "smax (at)", "s_end", "Fd_end", "end"
        for (i = 1; i <= n; i++) {
            split(order[i], w, ":")
            f = w[1]; sub(/.*\//, "", f)
            k = order[i]
            printf "%-10s %-6s %-3s %8.4f %8s %8s %8s %8s %17s %8s %8s %3s\n", f, w[2], w[3],
                (k in fpos) ? spos[k] / fpos[k] : 0,
                (k in fneg) ? sprintf("%8.4f", sneg[k] / fneg[k]) : "-",
                (k in a2 && k in a10) ? sprintf("%8.4f", (a10[k] - a2[k]) / 0.008) : "-",
                (k in b2 && k in b10) ? sprintf("%8.4f", (b10[k] - b2[k]) / -0.008) : "-",
                (order[i] in s3) ? sprintf("%8.4f", s3[order[i]] / mup) : "-",
                (order[i] in smax) ? sprintf("%.4f (%.2g)", smax[order[i]] / mup, fmax[order[i]]) : "-",
                (order[i] in send) ? sprintf("%8.4f", send[order[i]] / mup) : "-",
                (order[i] in fend) ? sprintf("%8.4g", fend[order[i]]) : "-",
                (order[i] in code) ? code[order[i]] : "-"
        }
    }' "$@"
