# Why the bare quasi-binomial GLM's 95 % CI at its rate maximum covered the seed truth's rate in only ~74 % of the
# field simulator's seasons (field_sim --binomial, issue 15, before the residual process), with R's glm alone. An
# analysis, not a test; run:
#   Rscript tests/sim/binomial_coverage.R
# Truth: the seed paper's rate-scale quadratic (core/ground_truth.cc SeedSurface), its maximum 88.725 % at the cube
# corner A=+1, B=-1, C=-1, which a Box-Behnken never runs. Trials as field_sim plays them: the 17 Box-Behnken runs and
# 8 of them again (here the first 8 in standard order; field_sim repeats the first 8 of its run order), 100 attempts,
# p = truth + N(0, 0.03) per trial. The rate's maximum is searched on a 0.1 grid of the cube (field_sim: SLSQP).
# Output (R 4.2.2, set.seed(1), 2000 seasons):
#   noiseless logit fit: argmax 1,-1,-1, fitted 84.26, truth there 88.72, truth max 88.725 at corner (1,-1,-1)
#   noiseless logit fit at (1,-1,-1): 84.26 vs truth 88.72; Pearson dispersion of the misfit alone 0.006
#   seasons 2000: logit CI covers truth at its argmax 80.8 %; at the fixed true argmax (1,-1,-1) 71.7 %; OLS at its
#     argmax 95.1 %
#   argmax at the corner (1,-1,-1) in 86.2 % of seasons; mean dispersion 1.40 (median 1.34); mean bias at argmax -2.94
#     points; mean z -0.87
# Reading: with expected counts (no noise at all) the logit quadratic fitted to the Box-Behnken's settings predicts
# 84.3 % at the corner where the truth is 88.7 %: a 4.5-point bias from the link alone (a quadratic in the rate is not
# one in its logit), invisible at the design's own settings (the misfit adds 0.006 to a dispersion of 1.3-1.4, so no
# lack-of-fit test or dispersion floor can see it) and large only where the design never went. The fitted rate is
# below the truth on average (-2.9 points), so it is not the winner's curse (which would put it above), and the
# dispersion is estimated about right (1.34 against the sampling's ~1.4). The least-squares quadratic covers 95 %
# because this truth is exactly in its model class; on the logistic truth it is the other way round (field_sim:
# binomial 95 %, OLS 94 %).
# Since then: that bare GLM is no longer the binomial surface. field_sim --binomial recommends by Recommend on
# Surrogate::FromBinomial, the GLM's quadratic as the trend of a Gaussian process on the logit scale with a Matérn-5/2
# residual (Laplace approximation), whose residual is there to widen the interval where the design never went - the
# link's bias this script shows. This script still fits the bare GLM (R has no such surface); it explains the bias,
# not today's numbers. field_sim --binomial --seeds 100 now prints (seeds 1..100; regret median / p90, points):
#   seed       OLS 0.0 / 6.8    binomial 0.0 / 6.8    coverage OLS 95 %  binomial 82 %   (bare GLM ~74 %)
#   quadratic  OLS 1.0 / 4.4    binomial 1.0 / 4.2    coverage OLS 90 %  binomial 95 %
#   peaks      OLS 16.7 / 31.6  binomial 17.4 / 31.3  coverage OLS 73 %  binomial 79 %
#   plateau    OLS 0.1 / 2.3    binomial 0.1 / 1.2    coverage OLS 58 %  binomial 81 %
#   ridge      OLS 2.4 / 8.6    binomial 2.5 / 8.0    coverage OLS 94 %  binomial 96 %
#   cliff      OLS 8.0 / 14.1   binomial 8.4 / 14.0   coverage OLS 59 %  binomial 61 %
# so the residual took the seed's coverage from ~74 % to 82 % but not to 93 %: 8 of --check's 12 criteria still fail
# (coverage on seed, peaks, plateau and cliff; median regret on four families, peaks, ridge and cliff among them -
# the fourth differs from OLS only below the table's rounding).
seedf <- function(a,b,c) 40.80 + 6.625*a - 3.125*b - 6.25*c + 9.25*a*b - 6.00*a*c + 13.50*b*c + 7.975*a^2 + 6.475*b^2 + 7.225*c^2
# The 3-factor Box-Behnken in standard order: AB edges, AC edges, BC edges, 5 centre runs.
edges <- cbind(c(-1, 1, -1, 1), c(-1, -1, 1, 1))
bbd <- as.data.frame(rbind(cbind(edges, 0), cbind(edges[, 1], 0, edges[, 2]), cbind(0, edges), matrix(0, 5, 3)))
names(bbd) <- c("a", "b", "c")
x <- bbd[c(1:17, 1:8),]
x$truth <- with(x, seedf(a,b,c))
fml <- cbind(s, n - s) ~ a + b + c + I(a*b) + I(a*c) + I(b*c) + I(a^2) + I(b^2) + I(c^2)
g <- expand.grid(a=seq(-1,1,0.1), b=seq(-1,1,0.1), c=seq(-1,1,0.1))
# (1) noiseless: expected counts on the 25 trials, infinite-data bias of the logit quadratic
x$n <- 100; x$s <- x$truth
f0 <- glm(fml, family=quasibinomial, data=x)
p0 <- predict(f0, newdata=g, type="response")*100
i0 <- which.max(p0)
cat(sprintf("noiseless logit fit: argmax %s, fitted %.2f, truth there %.2f, truth max %.3f at corner (1,-1,-1)\n",
    paste(g[i0,], collapse=","), p0[i0], with(g[i0,], seedf(a,b,c)), seedf(1,-1,-1)))
cat(sprintf("noiseless logit fit at (1,-1,-1): %.2f vs truth %.2f; Pearson dispersion of the misfit alone %.3f\n",
    100*predict(f0, newdata=data.frame(a=1,b=-1,c=-1), type="response"), seedf(1,-1,-1),
    sum(residuals(f0, type="pearson")^2)/f0$df.residual))
# (2) the seasons
set.seed(1)
S <- 2000
res <- matrix(NA, S, 8)
for (k in 1:S) {
  p <- pmin(pmax(x$truth/100 + 0.03*rnorm(nrow(x)), 0), 1)
  x$s <- rbinom(nrow(x), 100, p)
  f <- glm(fml, family=quasibinomial, data=x)
  pr <- predict(f, newdata=g, type="link", se.fit=TRUE)
  i <- which.max(pr$fit)
  q <- qt(0.975, f$df.residual)
  tr <- with(g[i,], seedf(a,b,c))/100
  lo <- plogis(pr$fit[i] - q*pr$se.fit[i]); hi <- plogis(pr$fit[i] + q*pr$se.fit[i])
  # same at the fixed true argmax (no winner's curse)
  pc <- predict(f, newdata=data.frame(a=1,b=-1,c=-1), type="link", se.fit=TRUE)
  loc <- plogis(pc$fit - q*pc$se.fit); hic <- plogis(pc$fit + q*pc$se.fit)
  # OLS on the rate at its own argmax
  o <- lm(I(100*s/n) ~ a + b + c + I(a*b) + I(a*c) + I(b*c) + I(a^2) + I(b^2) + I(c^2), data=x)
  po <- predict(o, newdata=g, se.fit=TRUE); j <- which.max(po$fit); qo <- qt(0.975, o$df.residual)
  tro <- with(g[j,], seedf(a,b,c))
  res[k,] <- c(lo <= tr & tr <= hi, loc <= seedf(1,-1,-1)/100 & seedf(1,-1,-1)/100 <= hic,
               summary(f)$dispersion, plogis(pr$fit[i]) - tr, i == which(g$a==1 & g$b==-1 & g$c==-1),
               po$fit[j]-qo*po$se.fit[j] <= tro & tro <= po$fit[j]+qo*po$se.fit[j],
               (plogis(pr$fit[i]) - tr)/ (plogis(pr$fit[i])*(1-plogis(pr$fit[i]))*pr$se.fit[i]), pr$se.fit[i])
}
cat(sprintf("seasons %d: logit CI covers truth at its argmax %.1f %%; at the fixed true argmax (1,-1,-1) %.1f %%; OLS at its argmax %.1f %%\n",
    S, 100*mean(res[,1]), 100*mean(res[,2]), 100*mean(res[,6])))
cat(sprintf("argmax at the corner (1,-1,-1) in %.1f %% of seasons; mean dispersion %.2f (median %.2f); mean bias at argmax %.2f points; mean z %.2f\n",
    100*mean(res[,5]), mean(res[,3]), median(res[,3]), 100*mean(res[,4]), mean(res[,7])))
