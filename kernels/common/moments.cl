// Moments kept lane by lane, merged into one. Each lane holds shifted sums
// of its finite values: count n, shift K (the lane's first value), s1 the sum
// of v - K and s2 that of (v - K)^2, so that M2 = s2 - s1^2 / n does not
// cancel when the mean dwarfs the spread. The lanes merge in lane order by
// the pairwise update of Chan, Golub and LeVeque (1979), always the same
// order, so the bits never depend on how the work was scheduled.
//
// Two spellings of the update round differently (with no lane yet merged,
// d nb / n need not give back d exactly, where d (nb / n) does), and each
// caller's results were recorded with its own:
// - STRATA_MERGE_RATIO: mean += d (nb / n), M2 += M2b + d^2 (na (nb / n)),
//   as the host's Moments::merge; the integrate kernel's chunks;
// - STRATA_MERGE_PRODUCT: mean += d nb / n, M2 += M2b + d^2 na nb / n; the
//   vegas kernel's hypercubes that fill all lanes.
// `form` is a constant at every call, so the branch folds away.
#define STRATA_MERGE_RATIO 0
#define STRATA_MERGE_PRODUCT 1
STRATA_INLINE void strata_merge_lanes(STRATA_ILANE cnt, STRATA_DLANE shift, STRATA_DLANE s1,
                                      STRATA_DLANE s2, const int form, double* n_out,
                                      double* mean_out, double* m2_out) {
  double k_l[STRATA_WIDTH], s1_l[STRATA_WIDTH], s2_l[STRATA_WIDTH];
  int n_l[STRATA_WIDTH];
  STRATA_STORE(cnt, n_l);
  STRATA_STORE(shift, k_l);
  STRATA_STORE(s1, s1_l);
  STRATA_STORE(s2, s2_l);
  double n = 0, mean = 0, m2 = 0;
  for (int l = 0; l < STRATA_WIDTH; ++l) {
    const double nb = (double)n_l[l];
    if (nb == 0) continue;
    const double mb = k_l[l] + s1_l[l] / nb;
    const double m2b = fmax(s2_l[l] - s1_l[l] * s1_l[l] / nb, 0.0);
    const double total = n + nb;
    const double delta = mb - mean;
    if (form == STRATA_MERGE_RATIO) {
      mean += delta * (nb / total);
      m2 += m2b + delta * delta * (n * (nb / total));
    } else {
      mean += delta * nb / total;
      m2 += m2b + delta * delta * n * nb / total;
    }
    n = total;
  }
  *n_out = n;
  *mean_out = mean;
  *m2_out = m2;
}
