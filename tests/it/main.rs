mod check;
mod serve;
